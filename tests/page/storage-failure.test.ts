/**
 * A recording when storage fails the way a full disk does: IndexedDB's put rejecting with
 * QuotaExceededError for a while, then taking writes again. The truth is what was recorded:
 * every reading pushed must be in the file, nothing after the failure lost once storage frees,
 * and a damaged store must still give a valid file that says what it lacks.
 */
import { describe, expect, it } from 'vitest';
import { type ChunkStore, type RecordingHeader, TraceRecorder } from '../../src/page/trace-recording';
import { assemble, finish, unfinished } from '../../src/page/trace-assembly';
import { ReadingKind } from '../../src/protocol/messages';
import { readTrace } from '../../src/core/trace';
import { describeRecording } from '../../src/page/recording-summary';

/** IndexedDB as a full disk behaves: every put rejects with QuotaExceededError while `full`; reads still work. */
class DiskStore implements ChunkStore {
  readonly m = new Map<string, unknown>();
  full = false;
  refused = 0;
  gets = 0;
  async put(k: string, v: unknown) {
    if (this.full) {
      this.refused++;
      throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
    }
    this.m.set(k, structuredClone(v));
  }
  async get(k: string) {
    this.gets++;
    return this.m.get(k);
  }
  async del(k: string) {
    this.m.delete(k);
  }
  async keys() {
    return [...this.m.keys()];
  }
}

const T0 = 1000;
const header = (): RecordingHeader => ({
  id: 'r1',
  startedAtIso: '2026-12-12T10:00:00.000Z',
  t0Ms: T0,
  keepPosition: false,
  device: 'test',
  userAgent: 'test',
  location: null,
});
const FAST = { retryDelaysMs: [1, 2, 4] };
const tick = () => new Promise((r) => setTimeout(r, 5));

/** One second of a phone's readings (60 Hz accelerometer, 10 Hz magnetometer), second `s` of the recording. */
function second(rec: TraceRecorder, s: number): void {
  for (let i = 0; i < 60; i++) {
    const t = T0 + s * 1000 + i * (1000 / 60);
    rec.reading(ReadingKind.Accelerometer, t, 0.1, 0.2, 9.8);
    if (i % 6 === 0) rec.reading(ReadingKind.Magnetometer, t, 10 + s, 20.5, -40.25);
  }
}

/** Records seconds [from, to), flushing once a second as the page's timer does. */
async function recordSeconds(rec: TraceRecorder, from: number, to: number): Promise<void> {
  for (let s = from; s < to; s++) {
    second(rec, s);
    void rec.flush();
    await tick();
  }
}

const maxGapMs = (t: Float64Array, stride: number) => {
  let gap = 0;
  for (let i = stride; i < t.length; i += stride) gap = Math.max(gap, t[i] - t[i - stride]);
  return gap;
};

describe('a recording while storage is full', () => {
  it('full for 9 s of 22 s: the rows wait in memory, the writer tries again, and once storage frees every reading is stored, in order', async () => {
    const store = new DiskStore();
    const rec = await TraceRecorder.start(header(), store, FAST);
    await recordSeconds(rec, 0, 5);
    store.full = true;
    await recordSeconds(rec, 5, 14);
    // While full: said, with how much is waiting; and a reload now would find only the first 5 s.
    const during = rec.info();
    expect(during.storageError).toBe('QuotaExceededError');
    expect(during.unsavedSeconds).toBeGreaterThan(8);
    expect(during.unsavedSeconds).toBeLessThan(10);
    expect(store.refused).toBeGreaterThan(1); // it tried again, not once
    expect((await assemble(header(), store)).seconds).toBeLessThan(5);
    store.full = false;
    await recordSeconds(rec, 14, 22);
    await rec.flush(); // resolves once everything is in storage
    expect(rec.info().storageError).toBeNull();
    expect(rec.info().unsavedBytes).toBe(0);
    // What storage holds alone (as after a reload) is the whole recording.
    const t = readTrace(JSON.parse(await (await assemble(header(), store)).blob.text()), 'stored');
    expect(t.magnetometer.rows).toBe(22 * 10);
    expect(t.accelerometer.rows).toBe(22 * 60);
    expect(maxGapMs(t.magnetometer.values, 4)).toBeLessThan(101);
    expect(maxGapMs(t.accelerometer.values, 4)).toBeLessThan(17.5);
    // The field's x (10 + second) says each second is there once, in order.
    expect(Array.from({ length: 22 }, (_, s) => t.magnetometer.values[s * 40 + 1])).toEqual(Array.from({ length: 22 }, (_, s) => 10 + s));
  });

  it('stopped while storage is still full: the file holds every reading, from storage and from memory, and says the end is only in memory', async () => {
    const store = new DiskStore();
    const rec = await TraceRecorder.start(header(), store, FAST);
    await recordSeconds(rec, 0, 4);
    store.full = true;
    await recordSeconds(rec, 4, 10);
    const a = await finish(rec, store);
    const t = readTrace(JSON.parse(await a.blob.text()), 'stopped while full');
    expect(t.magnetometer.rows).toBe(100);
    expect(t.accelerometer.rows).toBe(600);
    expect(a.fromMemory).toBeGreaterThan(0);
    const i = rec.info();
    const said = describeRecording(a, { keepPosition: false, unfinished: false, onlyInMemoryS: i.unsavedSeconds, lost: null });
    expect(said).toMatch(/^It holds 0:09 of readings \(rows: magnetometer 100, accelerometer 600\)/);
    expect(said).toMatch(/Storage is still full: the last (6|7) s are only in memory, so save the file now/);
    // The writer goes on: once storage frees, the stored copy is whole too.
    store.full = false;
    await rec.flush();
    expect((await assemble(header(), store)).streams.magnetometer!.rows).toBe(100);
  });

  it('the page closed while storage was full: a reload offers what reached storage and says the rest is lost', async () => {
    const store = new DiskStore();
    const rec = await TraceRecorder.start(header(), store, FAST);
    await recordSeconds(rec, 0, 5);
    store.full = true;
    await recordSeconds(rec, 5, 13);
    const i = rec.info(); // what the page notes, as it goes, while storage refuses
    await rec.close(); // the page is gone
    store.full = false;
    const h = (await unfinished(store)).header!;
    expect(h.id).toBe('r1');
    const a = await assemble(h, store);
    expect(a.seconds).toBeGreaterThan(4.8);
    expect(a.seconds).toBeLessThan(5);
    const said = describeRecording(a, {
      keepPosition: false,
      unfinished: true,
      onlyInMemoryS: 0,
      lost: { fromS: i.seconds - i.unsavedSeconds, toS: i.seconds },
    });
    expect(said).toMatch(/^It holds 0:04 of readings \(rows: magnetometer 50, accelerometer 300\)/);
    expect(said).toMatch(/It was not stopped, and 0:0[45]–0:12 never reached storage \(it was full\), so that part is lost\./);
    // Without the note: still said that it ends where the saving stopped.
    expect(describeRecording(a, { keepPosition: false, unfinished: true, onlyInMemoryS: 0, lost: null })).toMatch(/whatever came after 0:04 was not saved/);
  });

  it('storage full from the first write: the recording starts anyway, in memory, and is whole once storage frees', async () => {
    const store = new DiskStore();
    store.full = true;
    const rec = await TraceRecorder.start(header(), store, FAST);
    expect(rec.info().storageError).toBe('QuotaExceededError');
    await recordSeconds(rec, 0, 3);
    store.full = false;
    await rec.flush();
    const t = readTrace(JSON.parse(await (await assemble((await unfinished(store)).header!, store)).blob.text()), 'stored');
    expect(t.magnetometer.rows).toBe(30);
  });

  it('memory is bounded: past the limit new rows are dropped and counted, not kept without end', async () => {
    const store = new DiskStore();
    store.full = true;
    const rec = await TraceRecorder.start(header(), store, { ...FAST, maxUnsavedBytes: 20_000 });
    await recordSeconds(rec, 0, 20);
    const i = rec.info();
    expect(i.droppedRows).toBeGreaterThan(0);
    expect(i.unsavedBytes).toBeLessThan(20_000 + 100);
    await rec.close();
  });
});

describe('a damaged recording in storage', () => {
  const stored = async (chunks: Record<string, unknown>) => {
    const store = new DiskStore();
    store.m.set('rec.current', 'r1');
    store.m.set('rec.r1.header', header());
    for (const [k, v] of Object.entries(chunks)) store.m.set(k, v);
    return store;
  };

  it('a chunk that is not rows of the format (garbage, the wrong length, not a string, out of order) is left out and said; the file stays valid JSON', async () => {
    const store = await stored({
      'rec.r1.magnetometer.0': 'garbage',
      'rec.r1.magnetometer.1': '[100,1,2,3],[200,1,2,3]',
      'rec.r1.magnetometer.2': '[300,1,2]',
      'rec.r1.magnetometer.3': { not: 'text' },
      'rec.r1.magnetometer.4': '[150,1,2,3]', // before the last kept row (200)
      'rec.r1.magnetometer.6': '[600,1,2,3]', // 5 is missing
      'rec.r1.accelerometer.0': '[100,0,0,NaN]',
      'rec.r1.accelerometer.1': '[100,0,0,9.8]],[[',
      'rec.r1.accelerometer.2': '[150,0,0,9.8]',
    });
    const a = await assemble((await unfinished(store)).header!, store);
    const text = await a.blob.text();
    const t = readTrace(JSON.parse(text), 'damaged');
    expect(Array.from(t.magnetometer.values.filter((_, k) => k % 4 === 0))).toEqual([100, 200, 600]);
    expect(t.accelerometer.rows).toBe(1);
    expect(a.streams.magnetometer).toMatchObject({ rows: 3, damaged: 4, missing: 1 });
    expect(a.streams.accelerometer).toMatchObject({ rows: 1, damaged: 2, missing: 0 });
    expect(describeRecording(a, { keepPosition: false, unfinished: true, onlyInMemoryS: 0, lost: null })).toMatch(
      /Left out: 4 damaged pieces of the magnetometer readings; 1 piece of the magnetometer readings missing from storage; 2 damaged pieces of the accelerometer readings\./,
    );
  });

  it('a damaged index (a chunk count of 1e9, a chunk at index 1e9) costs a handful of reads, not a billion', async () => {
    const store = await stored({
      'rec.r1.counts': { magnetometer: 1e9, accelerometer: 1e9 },
      'rec.r1.magnetometer.0': '[100,1,2,3]',
      'rec.r1.magnetometer.1000000000': '[200,1,2,3]',
      'rec.r1.accelerometer.0': '[100,0,0,9.8]',
    });
    const a = await assemble((await unfinished(store)).header!, store);
    expect(store.gets).toBeLessThan(10);
    expect(a.strayKeys).toBe(1);
    expect(readTrace(JSON.parse(await a.blob.text()), 'bounded').magnetometer.rows).toBe(1);
  });

  it('a damaged header: no recording is offered, a message says why, and the next start is not asked again', async () => {
    const store = await stored({});
    store.m.set('rec.r1.header', { id: 'r1', startedAtIso: 'yesterday', t0Ms: 'x' });
    const u = await unfinished(store);
    expect(u.header).toBeNull();
    expect(u.header === null && u.problem).toMatch(/damaged/);
    expect(store.m.has('rec.current')).toBe(false);
  });

  it('readings that are not numbers never reach the file as NaN: left out and counted', async () => {
    const store = new DiskStore();
    const rec = await TraceRecorder.start(header(), store, FAST);
    rec.reading(ReadingKind.Magnetometer, T0 + 10, NaN, 1, 2);
    rec.reading(ReadingKind.Magnetometer, T0 + 20, 1, Infinity, 2);
    rec.reading(ReadingKind.Accelerometer, NaN, 0, 0, 9.8);
    rec.reading(ReadingKind.Magnetometer, T0 + 30, 1, 2, 3);
    rec.reading(ReadingKind.Accelerometer, T0 + 30, 0, 0, 9.8);
    const t = readTrace(JSON.parse(await (await finish(rec, store)).blob.text()), 'NaN');
    expect(t.magnetometer.rows).toBe(1);
    expect(t.accelerometer.rows).toBe(1);
    expect(rec.info().droppedRows).toBe(3);
  });
});
