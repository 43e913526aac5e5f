/**
 * The physical floor of a hold (issue #13): an oracle that knows when each hold began and the
 * phone's own iron, and averages every field reading and every gravity reading since then. No
 * causal filter can do better on a still hold; a good one comes close once it has settled.
 *
 * Pure: the hold's readings come in, headings (true north) of the top of the screen come out.
 */

export interface OracleInput {
  /** Magnetometer readings with the iron removed (noise kept): time, device-frame field µT. */
  mag: ReadonlyArray<{ tMs: number; mag: readonly number[] }>;
  /** Accelerometer rows [t, x, y, z], m/s². */
  accelerometer: ReadonlyArray<readonly number[]>;
  /** The holds: from when each turn finished to when the next began, ms. */
  windows: ReadonlyArray<{ startMs: number; endMs: number }>;
  declinationDeg: number;
}

/** The oracle's true heading at every magnetometer reading inside a hold (NaN outside one). */
export function oracleHeadings(x: OracleInput): Float64Array {
  const out = new Float64Array(x.mag.length).fill(NaN);
  let a = 0;
  for (const w of x.windows) {
    const m = [0, 0, 0],
      g = [0, 0, 0];
    while (a < x.accelerometer.length && x.accelerometer[a][0] < w.startMs) a++;
    let ai = a;
    for (let i = 0; i < x.mag.length; i++) {
      const r = x.mag[i];
      if (r.tMs < w.startMs || r.tMs >= w.endMs) continue;
      while (ai < x.accelerometer.length && x.accelerometer[ai][0] <= r.tMs) {
        const row = x.accelerometer[ai++];
        g[0] += row[1];
        g[1] += row[2];
        g[2] += row[3];
      }
      m[0] += r.mag[0];
      m[1] += r.mag[1];
      m[2] += r.mag[2];
      out[i] = topHeadingDeg(m, g, x.declinationDeg);
    }
  }
  return out;
}

/** The vector tilt compass on sums (their scale does not matter): heading of device y, true north. */
function topHeadingDeg(m: number[], g: number[], declinationDeg: number): number {
  // east = m × g, north = g × east; the top edge is device y = (0, 1, 0).
  const e = [m[1] * g[2] - m[2] * g[1], m[2] * g[0] - m[0] * g[2], m[0] * g[1] - m[1] * g[0]];
  const n = [g[1] * e[2] - g[2] * e[1], g[2] * e[0] - g[0] * e[2], g[0] * e[1] - g[1] * e[0]];
  const gn = Math.hypot(g[0], g[1], g[2]);
  const deg = (Math.atan2(e[1], n[1] / gn) * 180) / Math.PI + declinationDeg;
  return ((deg % 360) + 360) % 360;
}
