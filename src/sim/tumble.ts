/**
 * Synthetic calibration data with known answers: a phone tumbled by hand through every
 * orientation, its magnetometer distorted by a known hard-iron offset V and soft-iron matrix W
 * (raw = W·b + V + noise, b the Earth's field in the device frame).
 */
import { type M3, type V3, attitude, readings, rng, worldField } from './scenario';

export interface Distortion {
  offsetUt: V3;
  softIron: M3;
}

/** A random distortion: offset of `offsetUt` in a random direction, W = I + diagonal ±diag + symmetric off-diagonal ±off. */
export function randomDistortion(seed: number, offsetUt: number, diag = 0.12, off = 0.06): Distortion {
  const r = rng(seed);
  const u = () => r.uniform() * 2 - 1;
  let d: V3 = [r.normal(), r.normal(), r.normal()];
  const n = Math.hypot(...d);
  d = d.map((x) => (x / n) * offsetUt) as V3;
  const o1 = u() * off,
    o2 = u() * off,
    o3 = u() * off;
  const w: M3 = [1 + u() * diag, o1, o2, o1, 1 + u() * diag, o3, o2, o3, 1 + u() * diag];
  return { offsetUt: d, softIron: w };
}

export interface TumbleRow {
  tMs: number;
  raw: V3;
  acc: V3;
}

/**
 * `seconds` of tumbling at `hz`: yaw, pitch and roll run through incommensurate cycles so the
 * device's axes sweep the whole sphere, then (optionally) a still hold.
 */
export function tumble(opts: {
  seed: number;
  seconds: number;
  hz: number;
  fieldUt: number;
  inclinationDeg?: number;
  declinationDeg?: number;
  noiseUt?: number;
  distortion: Distortion;
  holdS?: number;
  holdAt?: [number, number, number];
}): TumbleRow[] {
  const r = rng(opts.seed + 1000);
  const field = worldField(opts.declinationDeg ?? 0, opts.inclinationDeg ?? 60, opts.fieldUt);
  const noise = opts.noiseUt ?? 0.4;
  const { offsetUt: v, softIron: w } = opts.distortion;
  const rows: TumbleRow[] = [];
  const total = opts.seconds + (opts.holdS ?? 0);
  const phase = [r.uniform(), r.uniform(), r.uniform()].map((p) => p * 2 * Math.PI);
  for (let k = 0; k * (1000 / opts.hz) <= total * 1000; k++) {
    const t = k / opts.hz;
    const [yaw, pitch, roll] =
      t <= opts.seconds
        ? [
            360 * Math.sin((2 * Math.PI * t) / 23 + phase[0]),
            175 * Math.sin((2 * Math.PI * t) / 11 + phase[1]),
            175 * Math.sin((2 * Math.PI * t) / 7.3 + phase[2]),
          ]
        : (opts.holdAt ?? [0, 0, 0]);
    const a = attitude(yaw, pitch, roll);
    const { mag, acc } = readings(a, field);
    const raw: V3 = [0, 1, 2].map((i) => w[3 * i] * mag[0] + w[3 * i + 1] * mag[1] + w[3 * i + 2] * mag[2] + v[i] + noise * r.normal()) as V3;
    rows.push({ tMs: 1000 + k * (1000 / opts.hz), raw, acc: [acc[0] + 0.04 * r.normal(), acc[1] + 0.04 * r.normal(), acc[2] + 0.04 * r.normal()] });
  }
  return rows;
}

export function attitudeAt(yaw: number, pitch: number, roll: number): M3 {
  return attitude(yaw, pitch, roll);
}

/**
 * The i-th of n orientations spread over every attitude, as the world's up and north in device
 * axes: up from a Fibonacci sphere, north turned about it by a golden-angle step of its own.
 * `i` may be fractional, for a lattice a little apart from the integer one.
 */
export function latticeOrientation(i: number, n: number): { up: V3; north: V3 } {
  const z = 1 - (2 * (i + 0.5)) / n,
    r = Math.sqrt(1 - z * z),
    phi = i * 2.399963;
  const up: V3 = [r * Math.cos(phi), r * Math.sin(phi), z];
  // Any unit vector perpendicular to up, then turned about up.
  const seed = Math.abs(up[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
  const dot = seed[0] * up[0] + seed[1] * up[1] + seed[2] * up[2];
  const e1 = [seed[0] - dot * up[0], seed[1] - dot * up[1], seed[2] - dot * up[2]];
  const n1 = Math.hypot(e1[0], e1[1], e1[2]);
  for (let k = 0; k < 3; k++) e1[k] /= n1;
  const e2 = [up[1] * e1[2] - up[2] * e1[1], up[2] * e1[0] - up[0] * e1[2], up[0] * e1[1] - up[1] * e1[0]];
  const a = i * 2.399963 * 1.7;
  const north = [0, 1, 2].map((k) => Math.cos(a) * e1[k] + Math.sin(a) * e2[k]) as V3;
  return { up, north };
}
