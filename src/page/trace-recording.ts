/**
 * The recorder: the raw readings the engine gets, written as trace format v1. Rows are kept
 * per stream in small arrays and flushed as JSON text chunks (every few seconds, and whenever the
 * page is hidden) to a chunk store, so a recording is never one growing string and survives the
 * page being closed; the file is assembled from the chunks as a Blob.
 */
import { deviceOrientationQuaternion } from '../core/orientation';
import { ReadingKind } from '../protocol/messages';

export type StreamName = 'magnetometer' | 'accelerometer' | 'gyroscope' | 'orientation' | 'screen' | 'geolocation';
const STREAMS: StreamName[] = ['magnetometer', 'accelerometer', 'gyroscope', 'orientation', 'screen', 'geolocation'];
const none = <T>(v: T): Record<StreamName, T> => ({ magnetometer: v, accelerometer: v, gyroscope: v, orientation: v, screen: v, geolocation: v });

export interface RecordingHeader {
  id: string;
  startedAtIso: string;
  /** Readings' clock (performance.now()) at the start: rows are written relative to it. */
  t0Ms: number;
  keepPosition: boolean;
  device: string;
  userAgent: string;
  location: { lat: number; lon: number; altKm: number; accuracyM: number } | null;
}

/** Where chunks go: IndexedDB in the app, memory in tests. */
export interface ChunkStore {
  put(key: string, value: unknown): Promise<void>;
  get(key: string): Promise<unknown>;
  del(key: string): Promise<void>;
}

export interface RecordingInfo { seconds: number; bytes: number; rows: number }

const r3 = (v: number) => Math.round(v * 1000) / 1000;
const r5 = (v: number) => Math.round(v * 1e5) / 1e5;

export class TraceRecorder {
  private readonly pending: Record<StreamName, string[]> = { magnetometer: [], accelerometer: [], gyroscope: [], orientation: [], screen: [], geolocation: [] };
  private readonly chunkCount: Record<StreamName, number> = none(0);
  private readonly quat = new Float64Array(4);
  private bytes = 0;
  private rows = 0;
  private lastTMs = 0;
  private flushing: Promise<void> = Promise.resolve();
  private readonly lastT: Record<StreamName, number> = none(-Infinity);

  constructor(readonly header: RecordingHeader, private readonly store: ChunkStore) {}

  static async start(header: RecordingHeader, store: ChunkStore): Promise<TraceRecorder> {
    const rec = new TraceRecorder(header, store);
    await store.put(`rec.${header.id}.header`, header);
    await store.put('rec.current', header.id);
    return rec;
  }

  private row(stream: StreamName, tMs: number, text: string): void {
    const t = r3(tMs - this.header.t0Ms);
    // The format wants t non-decreasing within a stream; a reading out of order is dropped.
    if (!(t >= this.lastT[stream])) return;
    this.lastT[stream] = t;
    this.pending[stream].push(`[${t},${text}]`);
    this.bytes += text.length + 12;
    this.rows++;
    this.lastTMs = Math.max(this.lastTMs, t);
  }

  /**
   * A reading, as the page sends it to the worker. The platform's attitudes go to the format's
   * `orientation` stream as quaternions (DeviceOrientation's angles turned into one); iOS's
   * compass heading has no stream of its own (its attitude is not a quaternion the page is given).
   */
  reading(kind: ReadingKind, tMs: number, a: number, b: number, c: number, d = 0): void {
    switch (kind) {
      case ReadingKind.Magnetometer: this.row('magnetometer', tMs, `${r3(a)},${r3(b)},${r3(c)}`); break;
      case ReadingKind.Accelerometer: this.row('accelerometer', tMs, `${r3(a)},${r3(b)},${r3(c)}`); break;
      case ReadingKind.Gyroscope: this.row('gyroscope', tMs, `${r5(a)},${r5(b)},${r5(c)}`); break;
      case ReadingKind.AbsoluteOrientation: this.quaternionRow(tMs, a, b, c, d); break;
      case ReadingKind.DeviceOrientationAbsolute:
        if (deviceOrientationQuaternion(this.quat, a, b, c)) this.quaternionRow(tMs, this.quat[0], this.quat[1], this.quat[2], this.quat[3]);
        break;
      case ReadingKind.Screen: this.row('screen', tMs, `${a}`); break;
      default: break;
    }
  }

  private quaternionRow(tMs: number, x: number, y: number, z: number, w: number): void {
    // The format wants a unit quaternion: one that is not is not a rotation, and is left out.
    const n = Math.hypot(x, y, z, w);
    if (!(Math.abs(n - 1) < 0.01)) return;
    // q and −q are the same rotation: written with w ≥ 0, so that the same attitude reads the same.
    const sign = w < 0 ? -1 : 1;
    const q = (v: number) => Math.round((sign * v / n) * 1e6) / 1e6;
    this.row('orientation', tMs, `${q(x)},${q(y)},${q(z)},${q(w)}`);
  }

  /** A position fix; kept only when the user chose to keep the position. */
  position(tMs: number, lat: number, lon: number, accuracyM: number, speedMps: number | null, courseDeg: number | null): void {
    if (!this.header.keepPosition) return;
    const n = (v: number | null) => (v === null || !Number.isFinite(v) ? 'null' : String(r3(v)));
    this.row('geolocation', tMs, `${lat.toFixed(7)},${lon.toFixed(7)},${n(accuracyM)},${n(speedMps)},${n(courseDeg)}`);
  }

  info(): RecordingInfo {
    return { seconds: this.lastTMs / 1000, bytes: this.bytes, rows: this.rows };
  }

  /** Writes what is pending as one chunk per stream; chained, so chunks keep their order. */
  flush(): Promise<void> {
    const writes: Array<[string, string]> = [];
    for (const s of STREAMS) {
      if (this.pending[s].length === 0) continue;
      writes.push([`rec.${this.header.id}.${s}.${this.chunkCount[s]++}`, this.pending[s].join(',')]);
      this.pending[s] = [];
    }
    this.flushing = this.flushing.then(async () => {
      for (const [k, v] of writes) await this.store.put(k, v);
      await this.store.put(`rec.${this.header.id}.counts`, { ...this.chunkCount });
    });
    return this.flushing;
  }

  /** Flushes and assembles the trace file from the chunks. */
  async finish(): Promise<Blob> {
    await this.flush();
    return assemble(this.header, this.store);
  }
}

/** Builds the trace file of a recording from its stored chunks (also for one left unfinished). */
export async function assemble(header: RecordingHeader, store: ChunkStore): Promise<Blob> {
  const counts = ((await store.get(`rec.${header.id}.counts`)) ?? {}) as Partial<Record<StreamName, number>>;
  const meta = {
    recordedAt: header.startedAtIso, device: header.device, userAgent: header.userAgent,
    source: 'recorded in the app', notes: `t in ms from the start of the recording; ${header.keepPosition ? 'with' : 'without'} the position`,
  };
  const parts: BlobPart[] = [`{"format":"compass-trace","version":1,"meta":${JSON.stringify(meta)}`];
  if (header.keepPosition && header.location) parts.push(`,"location":${JSON.stringify(header.location)}`);
  for (const s of STREAMS) {
    const n = counts[s] ?? 0;
    // magnetometer and accelerometer are required, even when empty
    if (n === 0 && s !== 'magnetometer' && s !== 'accelerometer') continue;
    parts.push(`,"${s}":[`);
    for (let i = 0; i < n; i++) {
      const chunk = await store.get(`rec.${header.id}.${s}.${i}`);
      if (typeof chunk === 'string' && chunk.length) parts.push(i > 0 ? ',' : '', chunk);
    }
    parts.push(']');
  }
  parts.push('}\n');
  return new Blob(parts, { type: 'application/json' });
}

/** Deletes a recording's chunks. */
export async function discard(header: RecordingHeader, store: ChunkStore): Promise<void> {
  const counts = ((await store.get(`rec.${header.id}.counts`)) ?? {}) as Partial<Record<StreamName, number>>;
  for (const s of STREAMS) for (let i = 0; i < (counts[s] ?? 0); i++) await store.del(`rec.${header.id}.${s}.${i}`);
  await store.del(`rec.${header.id}.counts`);
  await store.del(`rec.${header.id}.header`);
  if ((await store.get('rec.current')) === header.id) await store.del('rec.current');
}

/** A recording the page did not finish (closed, crashed), if any. */
export async function unfinished(store: ChunkStore): Promise<RecordingHeader | null> {
  const id = await store.get('rec.current');
  if (typeof id !== 'string') return null;
  const h = await store.get(`rec.${id}.header`);
  return h && typeof h === 'object' ? (h as RecordingHeader) : null;
}
