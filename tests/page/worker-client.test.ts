/**
 * The page's worker client with the real worker logic (handle) behind a fake Worker: a worker
 * that crashes or hangs is replaced, and the replacement knows the position, the manual
 * declination and the calibration, so it draws the same heading.
 */
import { describe, expect, it } from 'vitest';
import { WorkerClient, type WorkerLike } from '../../src/page/worker-client';
import { createWorkerState, events, handle } from '../../src/worker/handle';
import { type DrawState, type FromWorker, READING_STRIDE, ReadingKind, type ToWorker } from '../../src/protocol/messages';
import { nodeMagneticModel } from '../../src/node/node-model';
import { attitude, readings, worldField } from '../../src/sim/scenario';
import { randomDistortion, tumble } from '../../src/sim/tumble';
import type { MagCalibration } from '../../src/core/calibration/model';

const model = nodeMagneticModel();
const WHEN = Date.UTC(2026, 5, 1);

/** Runs handle() synchronously, like a worker that answers at once; can be made to hang. */
class FakeWorker implements WorkerLike {
  onmessage: ((ev: MessageEvent<FromWorker>) => void) | null = null;
  onerror: ((ev: Event) => void) | null = null;
  hung = false;
  terminated = false;
  readonly received: ToWorker['type'][] = [];
  private readonly ws = createWorkerState(model);
  postMessage(m: ToWorker): void {
    this.received.push(m.type);
    if (this.hung || this.terminated) return;
    const reply = handle(this.ws, m);
    if (reply) this.onmessage?.({ data: reply } as MessageEvent<FromWorker>);
  }
  terminate(): void {
    this.terminated = true;
  }
  crash(): void {
    this.onerror?.({ preventDefault() {} } as unknown as Event);
  }
}

function batch(): Float64Array {
  const f = model.fieldAt(60.17, 24.94, 0, WHEN);
  const { mag, acc } = readings(attitude(77, 3, -2), worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt));
  const n = 20;
  const buf = new Float64Array(n * READING_STRIDE);
  for (let i = 0; i < n; i++) {
    const m = i % 2 === 1;
    const v = m ? mag : acc;
    buf.set([m ? ReadingKind.Magnetometer : ReadingKind.Accelerometer, 1000 + i * 20, v[0], v[1], v[2], 0], i * READING_STRIDE);
  }
  return buf;
}

// A hard-iron offset the engine must subtract: readings here carry none, so a kept
// calibration shows as a heading that differs from the uncalibrated one.
const calibration: MagCalibration = {
  offsetUt: Float64Array.from([4, -3, 1]),
  softIron: Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]),
  fieldStrengthUt: 52,
  fitErrorPercent: 1,
  quality: 'good',
  solver: 4,
  samplesUsed: 100,
  coverage: 0.8,
};

describe('worker client', () => {
  it('a crashed worker is replaced; the new one gets hello, then the position, declination and calibration, and draws the same heading', () => {
    const workers: FakeWorker[] = [];
    const states: DrawState[] = [];
    const client = new WorkerClient(
      () => {
        const w = new FakeWorker();
        workers.push(w);
        return w;
      },
      (m) => {
        if (m.type === 'state') states.push(m.state);
      },
    );
    client.send({ type: 'position', latDeg: 60.17, lonDeg: 24.94, altKm: 0, epochMs: WHEN });
    client.send({ type: 'manual-declination', declinationDeg: 3 });
    client.setCalibration(calibration);
    client.send({ type: 'readings', readings: batch(), count: 20 });
    const before = states.at(-1)!;
    expect(before.headingDeg).not.toBeNull();
    expect(before.calibration).toBe('good');

    workers[0].crash();
    expect(client.restarts).toBe(1);
    expect(workers[0].terminated).toBe(true);
    expect(workers[1].received).toEqual(['hello', 'position', 'manual-declination', 'calibration']);
    client.send({ type: 'readings', readings: batch(), count: 20 });
    const after = states.at(-1)!;
    expect(after.headingDeg).toBeCloseTo(before.headingDeg!, 9);
    expect(after.declinationSource).toBe('manual');
    expect(after.calibration).toBe('good');
  });

  it('a worker that leaves readings unanswered past the limit is replaced; one that answers is not', () => {
    let now = 0;
    const workers: FakeWorker[] = [];
    const client = new WorkerClient(
      () => {
        const w = new FakeWorker();
        workers.push(w);
        return w;
      },
      () => {},
      { hangAfterMs: 2000, now: () => now },
    );
    client.send({ type: 'position', latDeg: 60.17, lonDeg: 24.94, altKm: 0, epochMs: WHEN });
    client.send({ type: 'readings', readings: batch(), count: 20 });
    now = 5000;
    client.check();
    expect(client.restarts).toBe(0); // it answered

    workers[0].hung = true;
    client.send({ type: 'readings', readings: batch(), count: 20 });
    now = 6500;
    client.check();
    expect(client.restarts).toBe(0); // not yet
    now = 7100;
    client.check();
    expect(client.restarts).toBe(1);
    expect(workers[1].received).toEqual(['hello', 'position']);
  });

  it('a reset is not undone by a fit the worker found just before it, still on its way to the page', () => {
    // Like compass.worker.ts (a reply, then events), but what the worker posts waits in a queue
    // until delivered, as it does between two threads.
    class QueuedWorker implements WorkerLike {
      onmessage: ((ev: MessageEvent<FromWorker>) => void) | null = null;
      onerror: ((ev: Event) => void) | null = null;
      readonly received: ToWorker[] = [];
      readonly outbox: FromWorker[] = [];
      private readonly ws = createWorkerState(model);
      postMessage(m: ToWorker): void {
        this.received.push(m);
        const reply = handle(this.ws, m);
        if (reply) this.outbox.push(reply);
        this.outbox.push(...events(this.ws));
      }
      deliver(): void {
        for (const m of this.outbox.splice(0)) this.onmessage?.({ data: m } as MessageEvent<FromWorker>);
      }
      terminate(): void {}
      crash(): void {
        this.onerror?.({ preventDefault() {} } as unknown as Event);
      }
    }
    const workers: QueuedWorker[] = [];
    const stored: MagCalibration[] = [];
    const states: DrawState[] = [];
    const client = new WorkerClient(
      () => {
        const w = new QueuedWorker();
        workers.push(w);
        return w;
      },
      (m) => {
        if (m.type === 'calibration') stored.push(m.calibration);
        if (m.type === 'state') states.push(m.state);
      },
    );
    // A phone with a 40 µT hard iron tumbled by hand: the background calibration finds it.
    const rows = tumble({ seed: 5, seconds: 120, hz: 20, fieldUt: 50, distortion: randomDistortion(5, 40) });
    let next = 0;
    const sendBatch = () => {
      const n = Math.min(20, rows.length - next);
      const buf = new Float64Array(2 * n * READING_STRIDE);
      for (let i = 0; i < n; i++) {
        const r = rows[next + i];
        buf.set([ReadingKind.Accelerometer, r.tMs, r.acc[0], r.acc[1], r.acc[2], 0], 2 * i * READING_STRIDE);
        buf.set([ReadingKind.Magnetometer, r.tMs, r.raw[0], r.raw[1], r.raw[2], 0], (2 * i + 1) * READING_STRIDE);
      }
      next += n;
      client.send({ type: 'readings', readings: buf, count: 2 * n });
    };
    const fitQueued = () => workers[0].outbox.some((m) => m.type === 'calibration');
    while (next < rows.length && !fitQueued()) {
      sendBatch();
      if (!fitQueued()) workers[0].deliver();
    }
    expect(fitQueued()).toBe(true);
    // The user taps Reset before the fit's message is handled.
    client.setCalibration(null);
    workers[0].deliver();
    expect(stored).toEqual([]);
    expect(states.at(-1)!.calibration).toBe('none');
    // A replacement worker is told of the reset, not of the stale fit.
    workers[0].crash();
    const resent = workers[1].received.find((m) => m.type === 'calibration');
    expect(resent).toMatchObject({ type: 'calibration', calibration: null });
    // Fits found after the reset are the page's to store again.
    workers[0] = workers[1];
    while (next < rows.length && stored.length === 0) {
      sendBatch();
      workers[0].deliver();
    }
    expect(stored.length).toBe(1);
    expect(stored[0].quality).not.toBe('none');
  });
});
