/**
 * Compass trace format v1 (docs/trace-format.md): reading and
 * validating a parsed trace, and writing one. Pure: the host parses JSON (and gunzips).
 *
 * The reader rejects, never repairs: every message names the file, the stream and the row.
 */
import { InputError, quoted } from './input-error';
import { ALT_KM_RANGE } from './declination';
import { parseIsoDateMs } from './iso-date';
import { MAX_TRACE_ROWS, TRACE_STREAMS, type TraceStreamName } from './trace-shape';
import { ScannedRows } from './trace-json';

export const TRACE_FORMAT = 'compass-trace';
export const TRACE_VERSION = 1;

export interface TraceMeta {
  recordedAt: string;
  device?: string;
  userAgent?: string;
  source?: string;
  notes?: string;
  [key: string]: unknown;
}

export interface TraceLocation {
  lat: number;
  lon: number;
  altKm: number;
  accuracyM?: number;
}

/** A stream as rows of equal width, flat: row i is values[i*width .. i*width+width). */
export interface TraceStream {
  width: number;
  rows: number;
  values: Float64Array;
}

export interface Trace {
  meta: TraceMeta;
  /** Epoch ms of meta.recordedAt. */
  recordedAtMs: number;
  location: TraceLocation | null;
  magnetometer: TraceStream;
  accelerometer: TraceStream;
  gyroscope: TraceStream | null;
  /** The platform's own fused attitude, [t, x, y, z, w], device → ENU (magnetic north). */
  orientation: TraceStream | null;
  screen: TraceStream | null;
  /**
   * iOS's own compass, as a page gets it: [t, headingDeg, accuracyDeg, betaDeg, gammaDeg] =
   * webkitCompassHeading (magnetic, clockwise, of the top edge), webkitCompassAccuracy (± degrees;
   * negative: iOS's compass not calibrated) and the event's tilt (null when the event has none).
   * An extension of the format (docs/trace-format.md): a reader that does not know it ignores it.
   */
  compassHeading: TraceStream | null;
  /** [t, lat, lon, accuracyM, speedMps, courseDeg], null speed/course as NaN. */
  geolocation: TraceStream | null;
  truth: { axis: 'screen-up' | 'camera' | 'auto'; heading: Array<[number, number | null]> } | null;
}

export class TraceError extends InputError {}

export { MAX_TRACE_ROWS };

/**
 * Bound on |t|, ms: 31 700 years of clock. Beyond it a time no longer keeps its milliseconds,
 * and from ~1.8e305 on the command's output (three decimals) would print as Infinity, not JSON.
 */
export const MAX_ABS_T_MS = 1e15;

/** The years a phone's recording can come from; a date outside them is a broken clock or field. */
export const RECORDED_YEARS: readonly [number, number] = [1970, 2100];

/** What a value that is not a finite number is, for the message: JSON's 1e400 arrives as Infinity. */
function notFinite(v: unknown): string {
  return typeof v === 'number' ? 'is a number out of range (beyond ±1.8e308)' : `must be a finite number, got ${quoted(v)}`;
}

function isObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

/** A stream's own check of row values[o .. o + width): a message, or null when it is fine. */
type RowCheck = (values: Float64Array, o: number) => string | null;

function readStream(file: string, name: TraceStreamName, raw: unknown, rowCheck?: RowCheck): TraceStream {
  const where = `${file}: ${name}`;
  const { width, nullableFrom } = TRACE_STREAMS[name];
  if (raw instanceof ScannedRows) return checkScannedRows(where, raw, width, rowCheck);
  if (!Array.isArray(raw)) throw new TraceError(`${where}: must be an array of rows`);
  if (raw.length > MAX_TRACE_ROWS) throw new TraceError(`${where}: ${raw.length} rows is more than the ${MAX_TRACE_ROWS} allowed`);
  const values = new Float64Array(raw.length * width);
  let lastT = -Infinity;
  for (let i = 0; i < raw.length; i++) {
    const row = raw[i];
    if (!Array.isArray(row)) throw new TraceError(`${where} row ${i}: must be an array, got ${typeof row}`);
    if (row.length !== width) throw new TraceError(`${where} row ${i}: expected ${width} values, got ${row.length}`);
    for (let k = 0; k < width; k++) {
      const v = row[k];
      if (v === null && nullableFrom !== undefined && k >= nullableFrom) {
        values[i * width + k] = NaN;
        continue;
      }
      if (typeof v !== 'number' || !Number.isFinite(v)) throw new TraceError(`${where} row ${i}: value ${k} ${notFinite(v)}`);
      values[i * width + k] = v;
    }
    lastT = checkRow(where, values, i, width, lastT, rowCheck);
  }
  return { width, rows: raw.length, values };
}

/** Row i's time (bounded, not before the last row's) and the stream's own check; returns row i's time. */
function checkRow(where: string, values: Float64Array, i: number, width: number, lastT: number, rowCheck: RowCheck | undefined): number {
  const t = values[i * width];
  if (Math.abs(t) > MAX_ABS_T_MS) throw new TraceError(`${where} row ${i}: t must be within ±${MAX_ABS_T_MS} ms, got ${t}`);
  if (t < lastT) throw new TraceError(`${where} row ${i}: t goes backwards (${t} after ${lastT})`);
  const bad = rowCheck?.(values, i * width);
  if (bad) throw new TraceError(`${where} row ${i}: ${bad}`);
  return t;
}

/** Rows the scan read straight into numbers (trace-json.ts): the same checks, with the same messages, as the rows of a parsed array. */
function checkScannedRows(where: string, raw: ScannedRows, width: number, rowCheck: RowCheck | undefined): TraceStream {
  if (raw.rows > MAX_TRACE_ROWS) throw new TraceError(`${where}: ${raw.rows} rows is more than the ${MAX_TRACE_ROWS} allowed`);
  if (raw.width !== width) throw new TraceError(`${where} row 0: expected ${width} values, got ${raw.width}`);
  const values = raw.values;
  let lastT = -Infinity;
  for (let i = 0; i < raw.rows; i++) {
    for (let k = 0; k < width; k++) {
      const v = values[i * width + k];
      // (A number beyond a double, 1e400, reads as Infinity, as JSON.parse reads it.)
      if (!Number.isFinite(v)) throw new TraceError(`${where} row ${i}: value ${k} ${notFinite(v)}`);
    }
    lastT = checkRow(where, values, i, width, lastT, rowCheck);
  }
  return { width, rows: raw.rows, values };
}

/** Validates a parsed trace. `file` names it in errors. */
export function readTrace(json: unknown, file: string): Trace {
  if (!isObject(json)) throw new TraceError(`${file}: a trace must be a JSON object`);
  if (json.format !== TRACE_FORMAT) throw new TraceError(`${file}: format must be "${TRACE_FORMAT}", got ${quoted(json.format)}`);
  if (json.version !== TRACE_VERSION) throw new TraceError(`${file}: unknown version ${quoted(json.version)} (this reader knows version ${TRACE_VERSION})`);
  if (!isObject(json.meta)) throw new TraceError(`${file}: meta is required and must be an object`);
  const recordedAt = json.meta.recordedAt;
  if (typeof recordedAt !== 'string') throw new TraceError(`${file}: meta.recordedAt is required (ISO-8601 date)`);
  const recordedAtMs = parseIsoDateMs(recordedAt);
  if (recordedAtMs === null) throw new TraceError(`${file}: meta.recordedAt is not an ISO 8601 date of a real day: ${quoted(recordedAt)}`);
  const year = new Date(recordedAtMs).getUTCFullYear();
  if (year < RECORDED_YEARS[0] || year >= RECORDED_YEARS[1])
    throw new TraceError(`${file}: meta.recordedAt must be a date from ${RECORDED_YEARS[0]} to ${RECORDED_YEARS[1] - 1}, got ${recordedAt}`);
  if (!('magnetometer' in json)) throw new TraceError(`${file}: magnetometer is required`);
  if (!('accelerometer' in json)) throw new TraceError(`${file}: accelerometer is required`);

  let location: TraceLocation | null = null;
  if (json.location !== undefined && json.location !== null) {
    const l = json.location;
    if (!isObject(l)) throw new TraceError(`${file}: location must be an object`);
    const { lat, lon } = l;
    const altKm = l.altKm ?? 0;
    if (typeof lat !== 'number' || !Number.isFinite(lat) || lat < -90 || lat > 90) throw new TraceError(`${file}: location.lat must be a number in [-90, 90]`);
    if (typeof lon !== 'number' || !Number.isFinite(lon)) throw new TraceError(`${file}: location.lon must be a finite number`);
    if (typeof altKm !== 'number' || !(altKm >= ALT_KM_RANGE[0] && altKm <= ALT_KM_RANGE[1]))
      throw new TraceError(
        `${file}: location.altKm must be a number of km in [${ALT_KM_RANGE[0]}, ${ALT_KM_RANGE[1]}] (the magnetic model's heights), got ${quoted(altKm)}`,
      );
    location = { lat, lon, altKm };
    if (typeof l.accuracyM === 'number') location.accuracyM = l.accuracyM;
  }

  const magnetometer = readStream(file, 'magnetometer', json.magnetometer);
  const accelerometer = readStream(file, 'accelerometer', json.accelerometer);
  const gyroscope = json.gyroscope === undefined ? null : readStream(file, 'gyroscope', json.gyroscope);
  const orientation =
    json.orientation === undefined
      ? null
      : readStream(file, 'orientation', json.orientation, (v, o) => {
          // A rotation is a unit quaternion; one far from unit length is not a rounding error but a wrong stream.
          const n = Math.hypot(v[o + 1], v[o + 2], v[o + 3], v[o + 4]);
          return Math.abs(n - 1) > 0.01 ? `the quaternion must have unit length, got ${n.toFixed(4)}` : null;
        });
  const compassHeading =
    json.compassHeading === undefined
      ? null
      : readStream(file, 'compassHeading', json.compassHeading, (v, o) =>
          v[o + 1] >= 0 && v[o + 1] <= 360 ? null : `the compass heading must be in [0, 360] degrees, got ${v[o + 1]}`,
        );
  const screen =
    json.screen === undefined
      ? null
      : readStream(file, 'screen', json.screen, (v, o) =>
          [0, 90, 180, 270].includes(v[o + 1]) ? null : `screen angle must be 0, 90, 180 or 270, got ${v[o + 1]}`,
        );
  const geolocation =
    json.geolocation === undefined
      ? null
      : readStream(file, 'geolocation', json.geolocation, (v, o) =>
          v[o + 1] < -90 || v[o + 1] > 90 ? `latitude must be in [-90, 90], got ${v[o + 1]}` : null,
        );

  let truth: Trace['truth'] = null;
  if (json.truth !== undefined) {
    const t = json.truth;
    if (!isObject(t)) throw new TraceError(`${file}: truth must be an object`);
    if (t.axis !== 'screen-up' && t.axis !== 'camera' && t.axis !== 'auto') {
      throw new TraceError(`${file}: truth.axis must be "screen-up", "camera" or "auto", got ${quoted(t.axis)}`);
    }
    if (!Array.isArray(t.heading)) throw new TraceError(`${file}: truth.heading must be an array of rows`);
    if (t.heading.length > MAX_TRACE_ROWS) throw new TraceError(`${file}: truth.heading has too many rows`);
    const heading: Array<[number, number | null]> = [];
    let lastT = -Infinity;
    for (let i = 0; i < t.heading.length; i++) {
      const row = t.heading[i];
      if (!Array.isArray(row) || row.length !== 2) throw new TraceError(`${file}: truth.heading row ${i}: expected [t, headingDeg]`);
      const [tt, h] = row;
      if (typeof tt !== 'number' || !(Math.abs(tt) <= MAX_ABS_T_MS))
        throw new TraceError(`${file}: truth.heading row ${i}: t must be a number within ±${MAX_ABS_T_MS} ms`);
      if (tt < lastT) throw new TraceError(`${file}: truth.heading row ${i}: t goes backwards`);
      if (h !== null && (typeof h !== 'number' || !Number.isFinite(h) || h < 0 || h >= 360)) {
        throw new TraceError(`${file}: truth.heading row ${i}: heading must be null or a number in [0, 360), got ${quoted(h)}`);
      }
      lastT = tt;
      heading.push([tt, h]);
    }
    truth = { axis: t.axis, heading };
  }

  return {
    meta: json.meta as TraceMeta,
    recordedAtMs,
    location,
    magnetometer,
    accelerometer,
    gyroscope,
    orientation,
    screen,
    compassHeading,
    geolocation,
    truth,
  };
}

/** The truth heading in force at time tMs (rows hold until the next row), or null. */
export function truthAt(truth: NonNullable<Trace['truth']>, tMs: number, cursor = { i: 0 }): number | null {
  const rows = truth.heading;
  if (rows.length === 0 || tMs < rows[0][0]) return null;
  let i = Math.min(cursor.i, rows.length - 1);
  if (rows[i][0] > tMs) i = 0;
  while (i + 1 < rows.length && rows[i + 1][0] <= tMs) i++;
  cursor.i = i;
  return rows[i][1];
}

/** Plain JSON form of a trace, for writing (rows back to arrays). */
export function traceToJson(trace: Trace): Record<string, unknown> {
  const rows = (s: TraceStream, nullableFrom = Infinity) => {
    const out: Array<Array<number | null>> = [];
    for (let i = 0; i < s.rows; i++) {
      const r: Array<number | null> = [];
      for (let k = 0; k < s.width; k++) {
        const v = s.values[i * s.width + k];
        r.push(k >= nullableFrom && Number.isNaN(v) ? null : v);
      }
      out.push(r);
    }
    return out;
  };
  const json: Record<string, unknown> = { format: TRACE_FORMAT, version: TRACE_VERSION, meta: trace.meta };
  if (trace.location) json.location = trace.location;
  // In the table's order (magnetometer and accelerometer, which every trace has, first).
  for (const [name, shape] of Object.entries(TRACE_STREAMS) as Array<[TraceStreamName, (typeof TRACE_STREAMS)[TraceStreamName]]>) {
    const s = trace[name];
    if (s) json[name] = rows(s, shape.nullableFrom);
  }
  if (trace.truth) json.truth = trace.truth;
  return json;
}
