/**
 * Readings gathered within one task and sent to the worker in one transferable buffer at the end
 * of it (a microtask), so a burst of sensor events costs one postMessage. Listeners (the
 * recorder, the silent-sensor watchdog) see every reading as it comes.
 *
 * The batcher starts closed: readings wait for the stored calibration to reach the worker
 * (IndexedDB answers in milliseconds; a second at most), so the first heading drawn is already
 * a calibrated one; the sensors start meanwhile, and nothing read is lost.
 */
import { READING_STRIDE, type ReadingKind } from '../protocol/messages';
import type { ReadingSink } from '../sensors/source';

export type SendReadings = (readings: Float64Array, count: number) => void;

export class ReadingBatcher {
  private batch = new Float64Array(16 * READING_STRIDE);
  private count = 0;
  private queued = false;
  private isOpen = false;
  private readonly listeners: ReadingSink[] = [];
  private readonly flushNow = () => this.flush();

  constructor(private readonly send: SendReadings) {}

  /** Every reading, as it is pushed. */
  listen(fn: ReadingSink): void {
    this.listeners.push(fn);
  }

  /** Lets readings go to the worker (those held so far go at once). */
  open(): void {
    this.isOpen = true;
    this.flush();
  }

  readonly push: ReadingSink = (kind: ReadingKind, tMs, a, b, c, d) => {
    if ((this.count + 1) * READING_STRIDE > this.batch.length) {
      const bigger = new Float64Array(this.batch.length * 2);
      bigger.set(this.batch);
      this.batch = bigger;
    }
    const o = this.count * READING_STRIDE,
      buf = this.batch;
    buf[o] = kind;
    buf[o + 1] = tMs;
    buf[o + 2] = a;
    buf[o + 3] = b;
    buf[o + 4] = c;
    buf[o + 5] = d;
    this.count++;
    for (const l of this.listeners) l(kind, tMs, a, b, c, d);
    if (!this.queued) {
      this.queued = true;
      queueMicrotask(this.flushNow);
    }
  };

  private flush(): void {
    this.queued = false;
    if (this.count === 0 || !this.isOpen) return;
    const buf = this.batch;
    const capacity = buf.length; // read before the transfer detaches it
    this.send(buf, this.count);
    this.batch = new Float64Array(capacity);
    this.count = 0;
  }
}
