/**
 * The sensor supervisor with sources that fail and come back (fake sources, fake clock): a
 * sensor lost is tried again with backoff and used once it is back, a refusal is not tried
 * again, and a silent sensor blanks the heading at once. The truth is the documented promise:
 * tries at growing intervals, never more than 5 s apart, so a sensor back is used within 5 s.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { ReadingKind } from '../../src/protocol/messages';
import { SENSOR_LOST, SensorSupervisor } from '../../src/page/sensor-supervisor';
import { StatusBoard } from '../../src/page/status-board';
import type { Candidate } from '../../src/sensors/choose-source';
import { type SourceHooks, SourceFailure } from '../../src/sensors/source';

const g = globalThis as Record<string, unknown>;

/** A magnetometer source that starts when `present`, and fails to (unreadable, or `refusal`) when not. */
function fakeMagnetometer() {
  const s = { present: true, refusal: null as SourceFailure | null, starts: [] as number[], hooks: null as SourceHooks | null };
  const candidate: Candidate = {
    id: 'magnetometer',
    start: (hooks) => {
      s.starts.push(Date.now());
      if (s.refusal) return Promise.reject(s.refusal);
      if (!s.present) return Promise.reject(new SourceFailure('unreadable', 'The magnetometer could not be started.'));
      s.hooks = hooks;
      hooks.sink(ReadingKind.Magnetometer, performance.now(), 1, 2, 3, 0);
      return Promise.resolve({ id: 'magnetometer', stop() {} });
    },
  };
  return { s, candidate };
}

/** A platform orientation source that always starts, and says whether it was stopped. */
function fakeOrientation() {
  const s = { stopped: 0, starts: 0, hooks: null as SourceHooks | null };
  const candidate: Candidate = {
    id: 'absolute-orientation',
    start: (hooks) => {
      s.starts++;
      s.hooks = hooks;
      hooks.sink(ReadingKind.AbsoluteOrientation, performance.now(), 0, 0, 0, 1);
      return Promise.resolve({
        id: 'absolute-orientation',
        stop() {
          s.stopped++;
        },
      });
    },
  };
  return { s, candidate };
}

function supervisor(c: Candidate | Candidate[], sink: (kind: ReadingKind) => void = () => {}) {
  const status = { textContent: '' };
  const el = { source: { textContent: '' }, flagTip: { hidden: true }, start: { hidden: true, onclick: null } };
  const seen = { stale: 0, live: 0 };
  const sup = new SensorSupervisor(
    el as never,
    new StatusBoard(status as never),
    {
      sink: (kind) => sink(kind),
      stale: () => {
        seen.stale++;
      },
      live: () => {
        seen.live++;
      },
      started: () => {},
    },
    () => [c].flat(),
  );
  return { sup, status, el, seen };
}

describe('the sensor supervisor', () => {
  beforeEach(() => {
    vi.useFakeTimers({ toFake: ['setTimeout', 'clearTimeout', 'Date', 'performance'] });
    g.document = { visibilityState: 'visible', addEventListener() {} };
    g.isSecureContext = true;
    g.window = globalThis;
  });
  afterEach(() => {
    vi.useRealTimers();
    delete g.document;
    delete g.isSecureContext;
    delete g.window;
  });

  it('a sensor lost while running is tried again, at growing intervals never over 5 s, and used once it is back', async () => {
    const { s, candidate } = fakeMagnetometer();
    const { sup, status, el, seen } = supervisor(candidate);
    sup.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(sup.running?.id).toBe('magnetometer');
    // The sensor goes (an error event after it started), and stays gone for 30 s.
    s.present = false;
    s.hooks!.onFault(new SourceFailure('unreadable', 'The magnetometer could not be started.'));
    expect(seen.stale).toBeGreaterThan(0);
    const said = new Set<string>();
    for (let t = 0; t < 30_000; t += 250) {
      await vi.advanceTimersByTimeAsync(250);
      said.add(status.textContent);
    }
    expect(sup.running).toBeNull();
    expect(el.source.textContent).toBe('Compass sensor lost');
    expect([...said].filter((x) => /No compass sensor on this device/.test(x))).toEqual([]);
    expect(said.has(SENSOR_LOST)).toBe(true);
    const gaps = s.starts.slice(2).map((t, i) => t - s.starts[i + 1]);
    expect(gaps.length).toBeGreaterThan(4);
    for (let i = 1; i < gaps.length; i++) expect(gaps[i]).toBeGreaterThanOrEqual(gaps[i - 1]);
    expect(Math.max(...gaps)).toBeLessThanOrEqual(5000);
    // Back: used within 5 s, the line cleared, the heading let through again.
    s.present = true;
    const liveBefore = seen.live;
    await vi.advanceTimersByTimeAsync(5000);
    expect(sup.running?.id).toBe('magnetometer');
    expect(status.textContent).toBe('');
    expect(seen.live).toBeGreaterThan(liveBefore);
  });

  it('a device without a working sensor at first: "no compass sensor", and one that starts working later is used', async () => {
    const { s, candidate } = fakeMagnetometer();
    s.present = false;
    const { sup, status } = supervisor(candidate);
    sup.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(status.textContent).toMatch(/No compass sensor on this device/);
    await vi.advanceTimersByTimeAsync(20_000);
    s.present = true;
    await vi.advanceTimersByTimeAsync(5000);
    expect(sup.running?.id).toBe('magnetometer');
  });

  it('a magnetometer that comes back replaces the orientation sensor that took over, within seconds; until then it is tried at growing intervals, quietly', async () => {
    const mag = fakeMagnetometer();
    const aos = fakeOrientation();
    mag.s.present = false;
    const kinds: ReadingKind[] = [];
    const { sup, status } = supervisor([mag.candidate, aos.candidate], (k) => kinds.push(k));
    sup.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(sup.running?.id).toBe('absolute-orientation');
    // Absent for 40 s: tried again, at most 15 s apart, and the line says nothing of it.
    const triesBefore = mag.s.starts.length;
    for (let t = 0; t < 40_000; t += 250) await vi.advanceTimersByTimeAsync(250);
    expect(sup.running?.id).toBe('absolute-orientation');
    const tries = mag.s.starts.slice(triesBefore);
    expect(tries.length).toBeGreaterThanOrEqual(3);
    expect(Math.max(...tries.slice(1).map((t, i) => t - tries[i]))).toBeLessThanOrEqual(15_000);
    expect(status.textContent).toBe('');
    // Back: used within the next try, the orientation sensor stopped, and only its readings reach the engine from then on.
    mag.s.present = true;
    const back = Date.now();
    while (sup.running?.id !== 'magnetometer' && Date.now() - back < 20_000) await vi.advanceTimersByTimeAsync(250);
    expect(sup.running?.id).toBe('magnetometer');
    expect(Date.now() - back).toBeLessThanOrEqual(15_000);
    expect(aos.s.stopped).toBe(1);
    kinds.length = 0;
    aos.s.hooks!.sink(ReadingKind.AbsoluteOrientation, performance.now(), 0, 0, 0, 1);
    mag.s.hooks!.sink(ReadingKind.Magnetometer, performance.now(), 1, 2, 3, 0);
    expect(kinds).toEqual([ReadingKind.Magnetometer]);
    // The best source runs: nothing more is tried.
    const starts = mag.s.starts.length + aos.s.starts;
    await vi.advanceTimersByTimeAsync(60_000);
    expect(mag.s.starts.length + aos.s.starts).toBe(starts);
  });

  it('a refused permission is said and not tried again (only the user can undo it)', async () => {
    const { s, candidate } = fakeMagnetometer();
    s.refusal = new SourceFailure('denied', 'Permission to use the magnetometer was refused.');
    const { sup, status, el } = supervisor(candidate);
    sup.start();
    await vi.advanceTimersByTimeAsync(60_000);
    expect(s.starts.length).toBe(1);
    expect(el.source.textContent).toBe('Sensors not allowed');
    expect(status.textContent).toMatch(/refused/);
  });

  it('a silent sensor: the heading is blanked on the first check past the silence, and let through again at its next reading', async () => {
    const { candidate } = fakeMagnetometer();
    const { sup, seen } = supervisor(candidate);
    sup.start();
    await vi.advanceTimersByTimeAsync(0);
    const stale = seen.stale;
    await vi.advanceTimersByTimeAsync(2600);
    sup.check(performance.now());
    expect(seen.stale).toBe(stale + 1);
    const live = seen.live;
    sup.noteReading(ReadingKind.Accelerometer, performance.now(), 0, 0, 9.8, 0);
    expect(seen.live).toBe(live); // the accelerometer does not move the heading: still silent
    sup.noteReading(ReadingKind.Magnetometer, performance.now(), 1, 2, 3, 0);
    expect(seen.live).toBe(live + 1);
  });
});
