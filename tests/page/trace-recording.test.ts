/** The recorder writes trace format v1 that the project's own reader accepts, from chunks, and keeps position only when asked. */
import { describe, expect, it } from 'vitest';
import { type ChunkStore, type RecordingHeader, TraceRecorder } from '../../src/page/trace-recording';
import { assemble, discard, finish, unfinished } from '../../src/page/trace-assembly';
import { ReadingKind } from '../../src/protocol/messages';
import { readTrace, traceToJson } from '../../src/core/trace';
import { CompassEngine } from '../../src/core/engine';
import { replayTrace } from '../../src/core/replay';

class MemoryStore implements ChunkStore {
  readonly m = new Map<string, unknown>();
  async put(k: string, v: unknown) {
    this.m.set(k, structuredClone(v));
  }
  async get(k: string) {
    return this.m.get(k);
  }
  async del(k: string) {
    this.m.delete(k);
  }
  async keys() {
    return [...this.m.keys()];
  }
}

const header = (keepPosition: boolean): RecordingHeader => ({
  id: 'r1',
  startedAtIso: '2026-12-12T10:00:00.000Z',
  t0Ms: 5000,
  keepPosition,
  device: 'test',
  userAgent: 'test',
  location: keepPosition ? { lat: 60.17, lon: 24.94, altKm: 0.01, accuracyM: 12 } : null,
});

async function record(keepPosition: boolean, store = new MemoryStore()) {
  const rec = await TraceRecorder.start(header(keepPosition), store);
  for (let i = 0; i < 300; i++) {
    const t = 5000 + i * (1000 / 60);
    rec.reading(ReadingKind.Accelerometer, t, 0.1, 0.2, 9.8);
    rec.reading(ReadingKind.Gyroscope, t, 0.001, -0.002, 0.003);
    if (i % 6 === 0) rec.reading(ReadingKind.Magnetometer, t, 10, 20.5, -40.25);
    if (i === 0) rec.reading(ReadingKind.Screen, t, 90, 0, 0);
    if (i % 60 === 0) rec.position(t, 60.17, 24.94, 12, null, null);
    if (i % 100 === 99) await rec.flush(); // as the timer and page hiding do
  }
  return { rec, store };
}

describe('trace recorder', () => {
  it('writes a v1 trace from chunks that readTrace accepts, with every stream and the screen angle', async () => {
    const { rec, store } = await record(false);
    expect(rec.info().rows).toBeGreaterThan(600);
    const text = await (await finish(rec, store)).blob.text();
    const t = readTrace(JSON.parse(text), 'recorded');
    expect(t.magnetometer.rows).toBe(50);
    expect(t.accelerometer.rows).toBe(300);
    expect(t.gyroscope!.rows).toBe(300);
    expect(t.screen!.rows).toBe(1);
    expect(t.magnetometer.values.slice(0, 4)).toEqual(Float64Array.from([0, 10, 20.5, -40.25]));
    expect([...store.m.keys()].filter((k) => k.startsWith('rec.r1.accelerometer.')).length).toBeGreaterThan(1);
    // The user did not keep the position: none in the file.
    expect(t.geolocation).toBeNull();
    expect(t.location).toBeNull();
  });

  it("records the platform's orientation: AbsoluteOrientationSensor's quaternion as it is, DeviceOrientation's angles turned into the same rotation", async () => {
    const store = new MemoryStore();
    const rec = await TraceRecorder.start(header(false), store);
    const h = (30 * Math.PI) / 180;
    // A flat phone whose top points 30° east of magnetic north, both ways.
    rec.reading(ReadingKind.AbsoluteOrientation, 5000, 0, 0, Math.sin(-h / 2), Math.cos(-h / 2));
    rec.reading(ReadingKind.DeviceOrientationAbsolute, 5020, 330, 0, 0);
    rec.reading(ReadingKind.AbsoluteOrientation, 5040, 0, 0, 0, 3); // not a rotation: left out
    const t = readTrace(JSON.parse(await (await finish(rec, store)).blob.text()), 'recorded');
    expect(t.orientation!.rows).toBe(2);
    const q = t.orientation!.values;
    for (let k = 1; k < 5; k++) expect(q[5 + k]).toBeCloseTo(q[k], 5);
    expect(q[3]).toBeCloseTo(Math.sin(-h / 2), 5);
  });

  it("records iOS's compass as it is given (heading, accuracy, tilt), and the replay's default path takes it as the page did", async () => {
    const store = new MemoryStore();
    const rec = await TraceRecorder.start(header(false), store);
    // A phone lying flat, still for 2 s, then turning at 10°/s: iOS's heading of its top edge is the truth (magnetic).
    const headingAt = (i: number) => (350 + 0.5 * Math.max(0, i - 40)) % 360;
    for (let i = 0; i < 100; i++) {
      const t = 5000 + i * 50;
      rec.reading(ReadingKind.Accelerometer, t, 0, 0, 9.81);
      // The last 20 readings: iOS says its compass needs calibrating (accuracy −1), and gives no tilt.
      if (i < 80) rec.reading(ReadingKind.WebkitCompass, t, headingAt(i), 12, 0, 0);
      else rec.reading(ReadingKind.WebkitCompass, t, headingAt(i), -1, NaN, NaN);
    }
    rec.reading(ReadingKind.WebkitCompass, 10_000, 400, 10, 0, 0); // not a heading: left out, counted
    const text = await (await finish(rec, store)).blob.text();
    const json = JSON.parse(text);
    expect(json.magnetometer).toEqual([]); // iOS gives a page no magnetometer; the stream is required, so empty
    expect(json.compassHeading[0]).toEqual([0, 350, 12, 0, 0]);
    expect(json.compassHeading[99]).toEqual([4950, 19.5, -1, null, null]);
    const trace = readTrace(json, 'ios');
    expect(trace.compassHeading!.rows).toBe(100);
    // The file round-trips (the missing tilt stays null).
    expect(traceToJson(trace).compassHeading).toEqual(json.compassHeading);

    const e = new CompassEngine({ backgroundCalibration: false });
    const out: Array<{ t: number; h: number | null; acc: number | null; why: string | null }> = [];
    replayTrace(trace, e, (s, _used, t) => out.push({ t, h: s.magneticHeadingDeg, acc: s.accuracyDeg, why: s.noHeadingReason }), { source: 'orientation' });
    expect(out).toHaveLength(100);
    // The heading is iOS's: still, to a fraction of a degree; turning, within 3° (the smoothing
    // holds a small change until it is more than jitter, then follows).
    for (const [i, o] of out.entries()) {
      if (i < 10 || i >= 80) continue;
      expect(o.h, `reading ${i}`).not.toBeNull();
      expect(Math.abs(((o.h! - headingAt(i) + 540) % 360) - 180), `reading ${i}`).toBeLessThan(i < 40 ? 0.5 : 3);
      expect(o.acc).toBeGreaterThanOrEqual(12);
    }
    // iOS's compass uncalibrated: no heading, with the reason, never the last one kept.
    for (const o of out.slice(80)) {
      expect(o.h).toBeNull();
      expect(o.why).toBe('os-uncalibrated');
    }
  });

  it('keeps the position only when asked', async () => {
    const { rec, store } = await record(true);
    const t = readTrace(JSON.parse(await (await finish(rec, store)).blob.text()), 'recorded');
    expect(t.geolocation!.rows).toBe(5);
    expect(t.location).toMatchObject({ lat: 60.17, lon: 24.94 });
  });

  it('a recording the page never finished is found, assembled from what was flushed, and can be discarded', async () => {
    const store = new MemoryStore();
    await record(false, store); // no finish(): the page was closed
    const h = (await unfinished(store)).header;
    expect(h?.id).toBe('r1');
    const t = readTrace(JSON.parse(await (await assemble(h!, store)).blob.text()), 'recovered');
    expect(t.accelerometer.rows).toBe(300);
    await discard(h!, store);
    expect(store.m.size).toBe(0);
  });
});
