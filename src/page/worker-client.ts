/**
 * The page's side of the worker: sends messages, and keeps what the worker must not forget
 * (position, manual declination, calibration) so that a worker that crashed or hung is
 * replaced by a new one that knows the same. A hang is a batch of readings left unanswered.
 * The page's calibration choices are numbered, so a fit the worker found from an earlier one
 * (a reset, then a fit that was already on its way) is dropped, not stored over the reset.
 */
import type { MagCalibration } from '../core';
import { type FromWorker, PROTOCOL_VERSION, type ToWorker } from '../protocol/messages';

export interface WorkerLike {
  postMessage(message: ToWorker, transfer?: Transferable[]): void;
  terminate(): void;
  onmessage: ((ev: MessageEvent<FromWorker>) => void) | null;
  onerror: ((ev: ErrorEvent | Event) => void) | null;
}

export interface WorkerClientSettings {
  /** Readings unanswered this long mean the worker hangs, ms. */
  hangAfterMs: number;
  now: () => number;
}

type ContextMessage = Extract<ToWorker, { type: 'position' | 'manual-declination' | 'calibration' | 'course-mode' }>;

export class WorkerClient {
  /** How many times the worker was replaced. */
  restarts = 0;
  private worker: WorkerLike;
  private readonly context = new Map<ContextMessage['type'], ContextMessage>();
  /** When the oldest unanswered batch was sent, or null. */
  private waitingSinceMs: number | null = null;
  private readonly settings: WorkerClientSettings;
  private calibrationEpoch = 0;

  constructor(
    private readonly create: () => WorkerLike,
    private readonly onMessage: (m: FromWorker) => void,
    settings: Partial<WorkerClientSettings> = {},
  ) {
    this.settings = { hangAfterMs: 2000, now: () => performance.now(), ...settings };
    this.worker = this.spawn();
  }

  /** The calibration to use from now on (stored, imported), or null to forget it (a reset). */
  setCalibration(calibration: MagCalibration | null): void {
    this.send({ type: 'calibration', calibration, epoch: ++this.calibrationEpoch });
  }

  /** Sends a control message; position, declination and calibration are kept for a restart. */
  send(m: ToWorker, transfer: Transferable[] = []): void {
    if (m.type === 'position' || m.type === 'manual-declination' || m.type === 'calibration' || m.type === 'course-mode') this.context.set(m.type, m);
    if (m.type === 'readings' && this.waitingSinceMs === null) this.waitingSinceMs = this.settings.now();
    this.worker.postMessage(m, transfer);
  }

  /** Call now and then (each animation frame): replaces a worker that stopped answering. */
  check(): void {
    if (this.waitingSinceMs !== null && this.settings.now() - this.waitingSinceMs > this.settings.hangAfterMs) this.restart();
  }

  restart(): void {
    this.worker.onmessage = null;
    this.worker.onerror = null;
    this.worker.terminate();
    this.restarts++;
    this.worker = this.spawn();
  }

  private spawn(): WorkerLike {
    const w = this.create();
    this.waitingSinceMs = null;
    w.onmessage = (ev) => {
      const m = ev.data;
      if (m.type === 'state') this.waitingSinceMs = null;
      if (m.type === 'calibration') {
        if (m.epoch !== this.calibrationEpoch) return; // found before the page's latest choice
        // The worker's own fit: a replacement worker starts from it.
        this.context.set('calibration', { type: 'calibration', calibration: m.calibration, epoch: m.epoch });
      }
      this.onMessage(m);
    };
    // An uncaught error inside the worker (or a failed load) ends it: start afresh.
    w.onerror = (ev) => {
      ev.preventDefault?.();
      this.restart();
    };
    w.postMessage({ type: 'hello', version: PROTOCOL_VERSION });
    for (const m of this.context.values()) w.postMessage(m);
    return w;
  }
}
