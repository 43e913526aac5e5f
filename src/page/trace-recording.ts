/**
 * The storage-backed recording: the raw readings the engine gets, written as trace format v1.
 * Rows are kept per stream in small arrays; each flush cuts them into one JSON text chunk per
 * stream and queues the chunks for one writer that puts them into a chunk store (IndexedDB) in
 * order. A chunk leaves memory only once the store has taken it: a rejected write (a full disk
 * says QuotaExceededError) keeps it, and everything queued after it, and the writer tries again
 * with backoff, so storage that frees again loses nothing. The file is assembled
 * (trace-assembly.ts) from the stored chunks and those still in memory.
 */
import { TRACE_STREAMS, type TraceStreamName, deviceOrientationQuaternion } from '../core';
import { ReadingKind } from '../protocol/messages';

export type StreamName = TraceStreamName;
/** The format's streams, in the order a file holds them. */
export const STREAMS = Object.keys(TRACE_STREAMS) as readonly StreamName[];
/** A record with a fresh `make()` for every stream. */
export const perStream = <T>(make: () => T): Record<StreamName, T> => Object.fromEntries(STREAMS.map((s) => [s, make()])) as Record<StreamName, T>;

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

/** Where chunks go: IndexedDB in the app, memory in tests. Any call may reject (storage full, blocked). */
export interface ChunkStore {
  put(key: string, value: unknown): Promise<void>;
  get(key: string): Promise<unknown>;
  del(key: string): Promise<void>;
  /** Every key in the store: the chunks a recording has are found here, never counted from a stored index. */
  keys(): Promise<IDBValidKey[]>;
}

export const headerKey = (id: string) => `rec.${id}.header`;
export const chunkKey = (id: string, s: StreamName, index: number) => `rec.${id}.${s}.${index}`;
export const CURRENT_KEY = 'rec.current';

/** A chunk not yet in storage: kept here until the store has taken it. */
export interface UnsavedChunk {
  stream: StreamName;
  index: number;
  text: string;
}

interface Write {
  key: string;
  value: unknown;
  chunk: UnsavedChunk | null;
  /** The recording's t of the chunk's first row, ms (0 for the header: without it nothing is recoverable). */
  firstT: number;
  bytes: number;
}

export interface RecordingInfo {
  /** The recording's length so far (its last row's t), seconds. */
  seconds: number;
  bytes: number;
  rows: number;
  /** The recording's time not yet in storage: from its oldest unsaved row to its last, seconds. */
  unsavedSeconds: number;
  unsavedBytes: number;
  /** The name of the storage's last refusal (QuotaExceededError for a full disk) while rows wait; null while writes go through. */
  storageError: string | null;
  /** Readings left out: not finite, out of order, or beyond the memory kept while storage refuses. */
  droppedRows: number;
}

/** After a refused write, the next tries (then the last one, over and over). */
export const RETRY_DELAYS_MS: readonly number[] = [500, 1000, 2000, 4000];
/**
 * While storage refuses, rows wait in memory up to this much (a recording makes about 6 kB a
 * second: over an hour); beyond it new rows are dropped, and counted, rather than the page's memory.
 */
export const MAX_UNSAVED_BYTES = 32e6;

const r3 = (v: number) => Math.round(v * 1000) / 1000;
const r5 = (v: number) => Math.round(v * 1e5) / 1e5;
const finite3 = (a: number, b: number, c: number) => Number.isFinite(a) && Number.isFinite(b) && Number.isFinite(c);
const errorName = (e: unknown) =>
  e && typeof e === 'object' && typeof (e as { name?: unknown }).name === 'string' ? (e as { name: string }).name : 'an unknown error';

export interface RecorderOptions {
  retryDelaysMs?: readonly number[];
  maxUnsavedBytes?: number;
}

export class TraceRecorder {
  private readonly pending = perStream<string[]>(() => []);
  private readonly pendingFirstT: Record<StreamName, number> = perStream(() => Infinity);
  private pendingBytes = 0;
  private readonly chunkCount: Record<StreamName, number> = perStream(() => 0);
  private readonly quat = new Float64Array(4);
  private readonly lastT: Record<StreamName, number> = perStream(() => -Infinity);
  private bytes = 0;
  private rows = 0;
  private dropped = 0;
  private lastTMs = 0;
  /** Written in order; the head is removed only once the store has taken it. */
  private readonly queue: Write[] = [];
  private queuedBytes = 0;
  private storageError: string | null = null;
  private attempt = 0;
  private retryTimer: ReturnType<typeof setTimeout> | null = null;
  private writing: Promise<void> | null = null;
  private closed = false;
  private drainWaiters: Array<() => void> = [];
  private readonly retryDelaysMs: readonly number[];
  private readonly maxUnsavedBytes: number;

  constructor(
    readonly header: RecordingHeader,
    private readonly store: ChunkStore,
    o: RecorderOptions = {},
  ) {
    this.retryDelaysMs = o.retryDelaysMs ?? RETRY_DELAYS_MS;
    this.maxUnsavedBytes = o.maxUnsavedBytes ?? MAX_UNSAVED_BYTES;
    // The header first: a recording is found again through it.
    this.enqueue({ key: headerKey(header.id), value: header, chunk: null, firstT: 0, bytes: 0 });
    this.enqueue({ key: CURRENT_KEY, value: header.id, chunk: null, firstT: 0, bytes: 0 });
  }

  /** Starts a recording and makes the first write; never rejects (a refusal shows in info() and is retried). */
  static async start(header: RecordingHeader, store: ChunkStore, o: RecorderOptions = {}): Promise<TraceRecorder> {
    const rec = new TraceRecorder(header, store, o);
    rec.pump();
    await rec.writing;
    return rec;
  }

  private row(stream: StreamName, tMs: number, text: string): void {
    const t = r3(tMs - this.header.t0Ms);
    // The format wants t non-decreasing within a stream; a reading out of order is dropped.
    if (!(t >= this.lastT[stream]) || this.queuedBytes + this.pendingBytes > this.maxUnsavedBytes) {
      this.dropped++;
      return;
    }
    this.lastT[stream] = t;
    if (this.pending[stream].length === 0) this.pendingFirstT[stream] = t;
    this.pending[stream].push(`[${t},${text}]`);
    const b = text.length + 12;
    this.bytes += b;
    this.pendingBytes += b;
    this.rows++;
    this.lastTMs = Math.max(this.lastTMs, t);
  }

  /**
   * A reading, as the page sends it to the worker. The platform's attitudes go to the format's
   * `orientation` stream as quaternions (DeviceOrientation's angles turned into one); iOS's
   * compass heading (its attitude is not a quaternion the page is given) to the `compassHeading`
   * stream with its accuracy and tilt, as the engine gets them.
   * A value that is not a finite number would make the file invalid JSON (NaN) or refused by
   * the format, so that reading is left out and counted.
   */
  reading(kind: ReadingKind, tMs: number, a: number, b: number, c: number, d = 0): void {
    if (!Number.isFinite(tMs)) {
      this.dropped++;
      return;
    }
    switch (kind) {
      case ReadingKind.Magnetometer:
      case ReadingKind.Accelerometer:
        if (!finite3(a, b, c)) {
          this.dropped++;
          return;
        }
        this.row(kind === ReadingKind.Magnetometer ? 'magnetometer' : 'accelerometer', tMs, `${r3(a)},${r3(b)},${r3(c)}`);
        break;
      case ReadingKind.Gyroscope:
        if (!finite3(a, b, c)) {
          this.dropped++;
          return;
        }
        this.row('gyroscope', tMs, `${r5(a)},${r5(b)},${r5(c)}`);
        break;
      case ReadingKind.AbsoluteOrientation:
        this.quaternionRow(tMs, a, b, c, d);
        break;
      case ReadingKind.DeviceOrientationAbsolute:
        if (deviceOrientationQuaternion(this.quat, a, b, c)) this.quaternionRow(tMs, this.quat[0], this.quat[1], this.quat[2], this.quat[3]);
        break;
      case ReadingKind.WebkitCompass:
        // The heading and its accuracy must be numbers (−1 stands for a missing accuracy, as iOS's own "not calibrated"); a tilt iOS did not give is null.
        if (!(a >= 0 && a <= 360) || !Number.isFinite(b)) {
          this.dropped++;
          return;
        }
        this.row('compassHeading', tMs, `${r3(a)},${r3(b)},${Number.isFinite(c) ? r3(c) : null},${Number.isFinite(d) ? r3(d) : null}`);
        break;
      case ReadingKind.Screen:
        if (a === 0 || a === 90 || a === 180 || a === 270) this.row('screen', tMs, `${a}`);
        else this.dropped++;
        break;
      default:
        break;
    }
  }

  private quaternionRow(tMs: number, x: number, y: number, z: number, w: number): void {
    // The format wants a unit quaternion: one that is not is not a rotation, and is left out.
    const n = Math.hypot(x, y, z, w);
    if (!(Math.abs(n - 1) < 0.01)) {
      this.dropped++;
      return;
    }
    // q and −q are the same rotation: written with w ≥ 0, so that the same attitude reads the same.
    const sign = w < 0 ? -1 : 1;
    const q = (v: number) => Math.round(((sign * v) / n) * 1e6) / 1e6;
    this.row('orientation', tMs, `${q(x)},${q(y)},${q(z)},${q(w)}`);
  }

  /** A position fix; kept only when the user chose to keep the position. */
  position(tMs: number, lat: number, lon: number, accuracyM: number, speedMps: number | null, courseDeg: number | null): void {
    if (!this.header.keepPosition) return;
    if (!Number.isFinite(tMs) || !finite3(lat, lon, accuracyM)) {
      this.dropped++;
      return;
    }
    const n = (v: number | null) => (v === null || !Number.isFinite(v) ? 'null' : String(r3(v)));
    this.row('geolocation', tMs, `${lat.toFixed(7)},${lon.toFixed(7)},${r3(accuracyM)},${n(speedMps)},${n(courseDeg)}`);
  }

  info(): RecordingInfo {
    let oldest = Infinity;
    for (const w of this.queue) oldest = Math.min(oldest, w.firstT);
    for (const s of STREAMS) oldest = Math.min(oldest, this.pendingFirstT[s]);
    return {
      seconds: this.lastTMs / 1000,
      bytes: this.bytes,
      rows: this.rows,
      unsavedSeconds: oldest === Infinity ? 0 : Math.max(0, this.lastTMs - oldest) / 1000,
      unsavedBytes: this.queuedBytes + this.pendingBytes,
      storageError: this.storageError,
      droppedRows: this.dropped,
    };
  }

  /** The chunks the store has not taken yet (for a file assembled while storage refuses). */
  unsaved(): UnsavedChunk[] {
    const out: UnsavedChunk[] = [];
    for (const w of this.queue) if (w.chunk) out.push(w.chunk);
    return out;
  }

  /**
   * Cuts what is pending into one chunk per stream and has the writer store it. Resolves when
   * everything queued is in storage (which, while storage refuses, may be much later).
   */
  flush(): Promise<void> {
    this.cut();
    const drained = new Promise<void>((resolve) => {
      this.drainWaiters.push(resolve);
    });
    this.pump();
    this.settle();
    return drained;
  }

  /**
   * Cuts what is pending, makes one write attempt at once (not waiting out a backoff), and
   * resolves when it is over, stored or not: what is still unsaved then is in unsaved().
   */
  async writeNow(): Promise<void> {
    this.cut();
    if (this.retryTimer !== null) {
      clearTimeout(this.retryTimer);
      this.retryTimer = null;
    }
    this.pump();
    await this.writing;
  }

  /** Stops writing for good (the recording was saved elsewhere or discarded); waits for a write under way. */
  async close(): Promise<void> {
    this.closed = true;
    if (this.retryTimer !== null) {
      clearTimeout(this.retryTimer);
      this.retryTimer = null;
    }
    await this.writing;
    this.settle();
  }

  private cut(): void {
    for (const s of STREAMS) {
      const rows = this.pending[s];
      if (rows.length === 0) continue;
      const index = this.chunkCount[s]++;
      const text = rows.join(',');
      this.enqueue({
        key: chunkKey(this.header.id, s, index),
        value: text,
        chunk: { stream: s, index, text },
        firstT: this.pendingFirstT[s],
        bytes: text.length,
      });
      this.pending[s] = [];
      this.pendingFirstT[s] = Infinity;
    }
    this.pendingBytes = 0;
  }

  private enqueue(w: Write): void {
    this.queue.push(w);
    this.queuedBytes += w.bytes;
  }

  /** Starts the writer unless it is running or waiting out a backoff. */
  private pump(): void {
    if (this.writing || this.retryTimer !== null || this.closed || this.queue.length === 0) return;
    // Rows queued while the last write was under way are picked up by the next pump.
    this.writing = this.writeQueue().finally(() => {
      this.writing = null;
      this.pump();
      this.settle();
    });
  }

  private async writeQueue(): Promise<void> {
    try {
      while (this.queue.length > 0 && !this.closed) {
        const w = this.queue[0];
        await this.store.put(w.key, w.value);
        this.queue.shift();
        this.queuedBytes -= w.bytes;
      }
      this.storageError = null;
      this.attempt = 0;
    } catch (e) {
      this.storageError = errorName(e);
      if (this.closed) return;
      const delay = this.retryDelaysMs[Math.min(this.attempt++, this.retryDelaysMs.length - 1)];
      this.retryTimer = setTimeout(() => {
        this.retryTimer = null;
        this.pump();
      }, delay);
    }
  }

  private settle(): void {
    if (this.writing || (this.queue.length > 0 && !this.closed)) return;
    const w = this.drainWaiters;
    this.drainWaiters = [];
    for (const resolve of w) resolve();
  }
}
