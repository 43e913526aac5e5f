/**
 * A trace as a browser would have handed it to the page: each motion stream resampled to the
 * rate Chrome delivers it at (the Generic Sensor API's cap: the Magnetometer at 10 Hz, the
 * Accelerometer, Gyroscope and orientation sensors at 60 Hz), so that the walks recorded at
 * 25–200 Hz are also scored at the rates the app really sees (`compass replay --rates browser`).
 *
 * The model, per stream (Blink's sensor proxy polls the platform's latest reading once a period
 * and fires `reading` only when it is a new one):
 * - boundaries every period from the stream's own first reading (each sensor is polled by its
 *   own timer, so the phases of the streams are independent; the first reading is delivered);
 * - at each boundary, the latest reading taken at or before it;
 * - not sent again when it is the reading already delivered, or has the same values (the
 *   Generic Sensor API sends only changes);
 * - stamped with the reading's own time, which is what `Sensor.timestamp` gives the page (the
 *   platform's event time, not the moment of the poll). Replay merges by stamp, so the up to one
 *   period a reading waits for its poll is not a lag the engine sees; what it loses is the
 *   readings between polls.
 * The screen, geolocation, `location` and the truth are kept as they are.
 *
 * Pure: a new trace, the input untouched (its unchanged streams shared, not copied).
 */
import type { Trace, TraceStream } from './trace';

/** Chrome's delivery rates, Hz (the Generic Sensor API's maximum frequencies on Android). */
export interface BrowserRates {
  magnetometerHz: number;
  accelerometerHz: number;
  gyroscopeHz: number;
  orientationHz: number;
}

export const CHROME_SENSOR_RATES: Readonly<BrowserRates> = {
  magnetometerHz: 10,
  accelerometerHz: 60,
  gyroscopeHz: 60,
  orientationHz: 60,
};

/** `native`: the streams as recorded; `browser`: as Chrome delivers them (`resampleToBrowserRates`). */
export type SensorRates = 'native' | 'browser';

function sameValues(v: Float64Array, a: number, b: number, width: number): boolean {
  for (let k = 1; k < width; k++) if (v[a + k] !== v[b + k]) return false;
  return true;
}

/**
 * One stream as polled every `1000 / hz` ms from its first reading: the latest reading at each
 * boundary, each reading at most once, a repeat of the last delivered values dropped, stamps kept.
 * A rate that is not a positive finite number leaves the stream as it is.
 */
export function resampleStream(s: TraceStream, hz: number): TraceStream {
  if (!(hz > 0) || !Number.isFinite(hz) || s.rows === 0) return s;
  const w = s.width,
    v = s.values,
    periodMs = 1000 / hz;
  const keep: number[] = [];
  const t0 = v[0];
  let i = 0; // the next reading not yet at or before the boundary
  let last = -1; // the reading delivered last
  for (let k = 0; ; k++) {
    // Boundaries as multiples of the period from t0 (no drift from adding the period up).
    const b = t0 + k * periodMs;
    while (i < s.rows && v[i * w] <= b) i++;
    const latest = i - 1;
    if (latest !== last && (last < 0 || !sameValues(v, latest * w, last * w, w))) keep.push(latest);
    last = latest;
    if (i >= s.rows) break;
    // Skip boundaries with no reading since the last one (a gap in the recording).
    const next = v[i * w];
    if (next > b + periodMs) k = Math.ceil((next - t0) / periodMs) - 1;
  }
  const values = new Float64Array(keep.length * w);
  for (let j = 0; j < keep.length; j++) values.set(v.subarray(keep[j] * w, keep[j] * w + w), j * w);
  return { width: w, rows: keep.length, values };
}

/** The trace as Chrome would have delivered it (see the file's comment). */
export function resampleToBrowserRates(trace: Trace, rates: Readonly<BrowserRates> = CHROME_SENSOR_RATES): Trace {
  return {
    ...trace,
    magnetometer: resampleStream(trace.magnetometer, rates.magnetometerHz),
    accelerometer: resampleStream(trace.accelerometer, rates.accelerometerHz),
    gyroscope: trace.gyroscope && resampleStream(trace.gyroscope, rates.gyroscopeHz),
    orientation: trace.orientation && resampleStream(trace.orientation, rates.orientationHz),
    // (compassHeading is only ever recorded in a browser, iOS's Safari: already at the rate a page gets.)
  };
}

/** The trace at the rates asked for: itself at `native`. */
export function traceAtRates(trace: Trace, rates: SensorRates = 'native'): Trace {
  return rates === 'browser' ? resampleToBrowserRates(trace) : trace;
}
