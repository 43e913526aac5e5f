/**
 * A recording's trace file, built from its chunks: those in storage (found by listing the
 * store's keys, never by a stored count, so a damaged count of 1e9 costs nothing) and those
 * still in memory. Storage is an edge: every chunk is checked to be rows of the format before it
 * goes into the file, and one that is not (damaged, unreadable, out of order) is left out and
 * counted, so the file is always valid JSON that says what it holds and what it lacks.
 */
import { TRACE_STREAMS } from '../core';
import {
  CURRENT_KEY,
  type ChunkStore,
  type RecordingHeader,
  STREAMS,
  type StreamName,
  type TraceRecorder,
  type UnsavedChunk,
  headerKey,
  perStream,
} from './trace-recording';

/** A chunk index above this is not one the recorder made (a chunk a second is 11 days of recording). */
export const MAX_CHUNK_INDEX = 1_000_000;

/** Stop waits this long for the last write before building the file from what it has. */
const FINISH_WAIT_MS = 2000;

export interface StreamSummary {
  rows: number;
  /** t of the first and last row kept, ms from the start of the recording. */
  firstT: number;
  lastT: number;
  /** Chunks left out: not rows of the format (or out of order), or that storage could not give back. */
  damaged: number;
  unreadable: number;
  /** Chunks that should be there (an index below the last one kept) and are not. */
  missing: number;
}

export interface AssembledRecording {
  blob: Blob;
  streams: Partial<Record<StreamName, StreamSummary>>;
  /** The last row's t over all streams, seconds (0 when there is none). */
  seconds: number;
  /** Chunks taken from memory because storage had not taken them yet. */
  fromMemory: number;
  /** Keys of this recording that are not chunks the recorder makes (an index out of range, a stray name). */
  strayKeys: number;
  /** Storage would not list its keys: the file holds only what was in memory. */
  storageUnreadable: boolean;
}

const emptySummary = (): StreamSummary => ({ rows: 0, firstT: Infinity, lastT: -Infinity, damaged: 0, unreadable: 0, missing: 0 });

/** The rows of one chunk, or null when it is not rows of the stream's format in order from `afterT`. */
function checkChunk(stream: StreamName, chunk: unknown, afterT: number): { rows: number; firstT: number; lastT: number } | null {
  if (typeof chunk !== 'string' || chunk.length === 0) return null;
  let rows: unknown;
  try {
    rows = JSON.parse(`[${chunk}]`);
  } catch {
    return null;
  }
  if (!Array.isArray(rows) || rows.length === 0) return null;
  const { width: len, nullableFrom = Infinity } = TRACE_STREAMS[stream];
  let prev = afterT;
  for (const r of rows) {
    if (!Array.isArray(r) || r.length !== len) return null;
    for (let k = 0; k < len; k++) {
      const v: unknown = r[k];
      // Only what the format lets be null (a fix's speed and course, the iOS compass's tilt).
      const mayBeNull = k >= nullableFrom;
      if (!(typeof v === 'number' && Number.isFinite(v)) && !(mayBeNull && v === null)) return null;
    }
    if (!(r[0] >= prev)) return null;
    prev = r[0];
  }
  return { rows: rows.length, firstT: rows[0][0], lastT: prev };
}

/** This recording's chunk indexes in storage, per stream, and how many of its keys are not chunks. */
async function storedChunks(id: string, store: ChunkStore): Promise<{ indexes: Record<StreamName, number[]>; stray: number; unreadable: boolean }> {
  const indexes = perStream<number[]>(() => []);
  const prefix = `rec.${id}.`;
  let stray = 0;
  let keys: IDBValidKey[];
  try {
    keys = await store.keys();
  } catch {
    return { indexes, stray, unreadable: true };
  }
  for (const k of keys) {
    if (typeof k !== 'string' || !k.startsWith(prefix)) continue;
    const rest = k.slice(prefix.length);
    if (rest === 'header' || rest === 'counts') continue; // counts: the index older versions kept, not trusted
    const m = /^([a-zA-Z]+)\.(\d{1,7})$/.exec(rest);
    const s = m?.[1] as StreamName | undefined;
    const i = m ? Number(m[2]) : NaN;
    if (!s || !STREAMS.includes(s) || !(i <= MAX_CHUNK_INDEX)) {
      stray++;
      continue;
    }
    indexes[s].push(i);
  }
  for (const s of STREAMS) indexes[s].sort((a, b) => a - b);
  return { indexes, stray, unreadable: false };
}

/** Builds the trace file of a recording from its stored chunks and those still in memory (also for one left unfinished). */
export async function assemble(header: RecordingHeader, store: ChunkStore, inMemory: readonly UnsavedChunk[] = []): Promise<AssembledRecording> {
  const { indexes, stray, unreadable } = await storedChunks(header.id, store);
  const memory = new Map<string, string>();
  for (const c of inMemory) memory.set(`${c.stream}.${c.index}`, c.text);
  const meta = {
    recordedAt: header.startedAtIso,
    device: header.device,
    userAgent: header.userAgent,
    source: 'recorded in the app',
    notes: `t in ms from the start of the recording; ${header.keepPosition ? 'with' : 'without'} the position`,
  };
  const parts: BlobPart[] = [`{"format":"compass-trace","version":1,"meta":${JSON.stringify(meta)}`];
  if (header.keepPosition && header.location) parts.push(`,"location":${JSON.stringify(header.location)}`);
  const streams: Partial<Record<StreamName, StreamSummary>> = {};
  let lastT = 0;
  let fromMemory = 0;
  for (const s of STREAMS) {
    const all = new Set(indexes[s]);
    for (const c of inMemory) if (c.stream === s) all.add(c.index);
    const order = [...all].sort((a, b) => a - b);
    // magnetometer and accelerometer are required, even when empty
    if (order.length === 0 && s !== 'magnetometer' && s !== 'accelerometer') continue;
    const sum = emptySummary();
    parts.push(`,"${s}":[`);
    let kept = 0;
    let lastKeptIndex = -1;
    for (const i of order) {
      let chunk: unknown = memory.get(`${s}.${i}`);
      if (chunk !== undefined) fromMemory++;
      else {
        try {
          chunk = await store.get(`rec.${header.id}.${s}.${i}`);
        } catch {
          sum.unreadable++;
          continue;
        }
      }
      const ok = checkChunk(s, chunk, sum.lastT);
      if (!ok) {
        sum.damaged++;
        continue;
      }
      // A comma only between chunks kept, so a chunk left out never leaves `[,` behind.
      parts.push(kept > 0 ? ',' : '', chunk as string);
      kept++;
      lastKeptIndex = i;
      sum.rows += ok.rows;
      sum.firstT = Math.min(sum.firstT, ok.firstT);
      sum.lastT = ok.lastT;
    }
    // Gaps are counted up to the last chunk kept: a damaged stray far beyond says nothing of a gap.
    sum.missing = lastKeptIndex + 1 - order.filter((i) => i <= lastKeptIndex).length;
    parts.push(']');
    streams[s] = sum;
    if (sum.rows > 0) lastT = Math.max(lastT, sum.lastT);
  }
  parts.push('}\n');
  return { blob: new Blob(parts, { type: 'application/json' }), streams, seconds: lastT / 1000, fromMemory, strayKeys: stray, storageUnreadable: unreadable };
}

/**
 * A recording just stopped: one more write attempt at once, then its file from storage and from
 * the chunks storage still refuses (which stay queued, and are written once it takes them).
 */
export async function finish(rec: TraceRecorder, store: ChunkStore): Promise<AssembledRecording> {
  // A write that never settles (a blocked database) must not keep the file from the user.
  await Promise.race([rec.writeNow(), new Promise((resolve) => setTimeout(resolve, FINISH_WAIT_MS))]);
  return assemble(rec.header, store, rec.unsaved());
}

/** Deletes a recording: every key it has in storage. */
export async function discard(header: RecordingHeader, store: ChunkStore): Promise<void> {
  const prefix = `rec.${header.id}.`;
  for (const k of await store.keys()) if (typeof k === 'string' && k.startsWith(prefix)) await store.del(k);
  if ((await store.get(CURRENT_KEY)) === header.id) await store.del(CURRENT_KEY);
}

const isObject = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null;
const finite = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

/**
 * A recording the page did not finish (closed, crashed), if any. The stored header is checked
 * as any stored record is: one that is damaged yields null and a message, and is forgotten.
 */
export async function unfinished(store: ChunkStore): Promise<{ header: RecordingHeader } | { header: null; problem: string | null }> {
  const id = await store.get(CURRENT_KEY);
  if (id === undefined) return { header: null, problem: null };
  const h = typeof id === 'string' && /^[\w-]{1,40}$/.test(id) ? await store.get(headerKey(id)) : undefined;
  if (
    typeof id === 'string' &&
    isObject(h) &&
    h.id === id &&
    typeof h.startedAtIso === 'string' &&
    Number.isFinite(Date.parse(h.startedAtIso)) &&
    finite(h.t0Ms) &&
    typeof h.keepPosition === 'boolean'
  ) {
    const l = h.location;
    const location =
      isObject(l) && finite(l.lat) && finite(l.lon) && finite(l.altKm) && finite(l.accuracyM) && Math.abs(l.lat) <= 90 && Math.abs(l.lon) <= 180
        ? { lat: l.lat, lon: l.lon, altKm: l.altKm, accuracyM: l.accuracyM }
        : null;
    return {
      header: {
        id,
        startedAtIso: h.startedAtIso,
        t0Ms: h.t0Ms,
        keepPosition: h.keepPosition,
        location,
        device: typeof h.device === 'string' ? h.device : '',
        userAgent: typeof h.userAgent === 'string' ? h.userAgent : '',
      },
    };
  }
  await store.del(CURRENT_KEY).catch(() => {});
  return { header: null, problem: 'A recording was left unfinished, but its record in storage is damaged; it cannot be offered.' };
}
