/**
 * Whether a trace's streams are in the units the format says (µT, m/s²). The commonest
 * mistakes are a factor away: a magnetometer in nT reads ~1000× the Earth's 22–67 µT, one in
 * gauss ~0.01×, an accelerometer in g ~1/9.81 of gravity. The engine then refuses every
 * reading or tilts wrongly without a word; naming the likely unit tells the user what to fix.
 */
import type { Trace, TraceStream } from './trace';

/** The Earth's field at the surface, µT (NOAA: 22 µT off Brazil to 67 µT near the south magnetic pole). */
const EARTH_FIELD_UT: readonly [number, number] = [22, 67];
/**
 * What a raw µT magnetometer can read: the Earth's field plus the phone's own hard iron (the
 * Nexus 5's is ~420 µT), up to where phone sensors saturate (~4900 µT for AKM's). Above it the
 * unit is ~1000× too small (nT); below the floor (a fifth of the weakest field) ~100× too large (gauss).
 */
const RAW_FIELD_UT: readonly [number, number] = [5, 5000];
const GRAVITY = 9.80665;

/** Median vector length of at most ~1000 rows spread over the stream (rows past the first t column). */
function medianNorm(s: TraceStream): number {
  if (s.rows === 0) return NaN;
  const step = Math.max(1, Math.floor(s.rows / 1000));
  const norms: number[] = [];
  for (let i = 0; i < s.rows; i += step) {
    const o = i * s.width;
    norms.push(Math.hypot(s.values[o + 1], s.values[o + 2], s.values[o + 3]));
  }
  norms.sort((a, b) => a - b);
  return norms[norms.length >> 1];
}

const fmt = (v: number) => (v >= 100 ? v.toFixed(0) : v >= 1 ? v.toFixed(1) : v.toPrecision(2));

/** One sentence per stream that looks to be in the wrong unit; empty when both look right. */
export function unitProblems(trace: Trace): string[] {
  const out: string[] = [];
  const [lo, hi] = EARTH_FIELD_UT;
  const b = medianNorm(trace.magnetometer);
  if (b > RAW_FIELD_UT[1])
    out.push(`the magnetometer reads ${fmt(b)} (median), ~1000× the Earth's ${lo}–${hi} µT and beyond what a phone's sensor reaches: likely nT, not µT`);
  else if (b < RAW_FIELD_UT[0] && b > RAW_FIELD_UT[0] / 1000)
    out.push(`the magnetometer reads ${fmt(b)} (median), ~0.01× the Earth's ${lo}–${hi} µT: likely gauss, not µT`);
  const a = medianNorm(trace.accelerometer);
  // A phone held or carried reads ~1 g on average; 0.7–1.4 m/s² is no phone's reading in m/s² with gravity in.
  if (a >= 0.7 && a <= 1.4) out.push(`the accelerometer reads ${fmt(a)} (median), ~1/9.81 of gravity's ${GRAVITY.toFixed(2)} m/s²: likely g, not m/s²`);
  return out;
}
