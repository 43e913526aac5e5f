/**
 * Physical scenarios with known answers, built independently of the engine: a field in the
 * world frame (ENU) from declination, inclination and strength; an attitude from heading,
 * pitch and roll; and the readings a W3C device would report in that attitude.
 *
 * Attitude convention (this helper's own, spelled out so tests read physically): start flat,
 * screen up, top edge at true north (device x east, y north, z up); roll by `rollDeg` about the
 * device's y axis (positive: the right edge goes down), then pitch by `pitchDeg` about the
 * device's x axis (positive: the top edge goes up), then turn by `yawDeg` clockwise seen from above.
 */

export type V3 = [number, number, number];
/** Row-major 3×3: columns are the device axes expressed in ENU. */
export type M3 = [number, number, number, number, number, number, number, number, number];

export const G = 9.80665;

const rad = (d: number) => (d * Math.PI) / 180;

/** Earth's field in ENU, µT, for a place with this declination (east +), inclination (down +) and strength. */
export function worldField(declinationDeg: number, inclinationDeg: number, strengthUt: number): V3 {
  const h = strengthUt * Math.cos(rad(inclinationDeg));
  return [h * Math.sin(rad(declinationDeg)), h * Math.cos(rad(declinationDeg)), -strengthUt * Math.sin(rad(inclinationDeg))];
}

function mul(a: M3, b: M3): M3 {
  const o = new Array(9).fill(0) as M3;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) o[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return o;
}
const rotX = (d: number): M3 => {
  const c = Math.cos(rad(d)),
    s = Math.sin(rad(d));
  return [1, 0, 0, 0, c, -s, 0, s, c];
};
const rotY = (d: number): M3 => {
  const c = Math.cos(rad(d)),
    s = Math.sin(rad(d));
  return [c, 0, s, 0, 1, 0, -s, 0, c];
};
/** A turn counter-clockwise seen from above by d degrees (the heading of anything it turns goes down by d). */
export const rotZ = (d: number): M3 => {
  const c = Math.cos(rad(d)),
    s = Math.sin(rad(d));
  return [c, -s, 0, s, c, 0, 0, 0, 1];
};

export function multiply(a: M3, b: M3): M3 {
  return mul(a, b);
}

/** Shepperd's method: the unit quaternion [x, y, z, w] of a rotation matrix (row-major), independent of the engine's code. */
export function quaternionOf(m: M3): [number, number, number, number] {
  const [m00, m01, m02, m10, m11, m12, m20, m21, m22] = m;
  const tr = m00 + m11 + m22;
  if (tr > 0) {
    const s = Math.sqrt(tr + 1) * 2;
    return [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, s / 4];
  }
  if (m00 > m11 && m00 > m22) {
    const s = Math.sqrt(1 + m00 - m11 - m22) * 2;
    return [s / 4, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s];
  }
  if (m11 > m22) {
    const s = Math.sqrt(1 + m11 - m00 - m22) * 2;
    return [(m01 + m10) / s, s / 4, (m12 + m21) / s, (m02 - m20) / s];
  }
  const s = Math.sqrt(1 + m22 - m00 - m11) * 2;
  return [(m02 + m20) / s, (m12 + m21) / s, s / 4, (m10 - m01) / s];
}

/** Device → world rotation. */
export function attitude(yawDeg: number, pitchDeg: number, rollDeg: number): M3 {
  // Intrinsic roll then pitch are extrinsic in the reverse order: R = Rz(−yaw) · Rx(pitch) · Ry(roll).
  return mul(rotZ(-yawDeg), mul(rotX(pitchDeg), rotY(rollDeg)));
}

/** world = R · device */
export function toWorld(r: M3, v: V3): V3 {
  return [r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2], r[6] * v[0] + r[7] * v[1] + r[8] * v[2]];
}
/** device = Rᵀ · world */
export function toDevice(r: M3, v: V3): V3 {
  return [r[0] * v[0] + r[3] * v[1] + r[6] * v[2], r[1] * v[0] + r[4] * v[1] + r[7] * v[2], r[2] * v[0] + r[5] * v[1] + r[8] * v[2]];
}

/** What a still device reads: field (µT) and specific force (m/s², up, so flat reads +g on z). */
export function readings(r: M3, fieldEnu: V3): { mag: V3; acc: V3 } {
  return { mag: toDevice(r, fieldEnu), acc: toDevice(r, [0, 0, G]) };
}

/**
 * The reference directions in device coordinates, from their definitions in trace-format.md:
 * `camera` is device −z; `screen-up` is the top of the screen as the user sees it, i.e. the
 * device's top edge turned clockwise (as the user sees the screen) by the screen angle, because
 * a screen angle of a means the device itself was turned a degrees counter-clockwise.
 */
export function referenceDevice(axis: 'screen-up' | 'camera', screenAngleDeg: number): V3 {
  if (axis === 'camera') return [0, 0, -1];
  return [Math.round(Math.sin(rad(screenAngleDeg))), Math.round(Math.cos(rad(screenAngleDeg))), 0];
}

/** True heading (from true north, clockwise) of a device direction in an attitude; null when vertical. */
export function trueHeadingOf(r: M3, dirDevice: V3): number | null {
  const w = toWorld(r, dirDevice);
  const horiz = Math.hypot(w[0], w[1]);
  if (horiz < 1e-9) return null;
  const h = (Math.atan2(w[0], w[1]) * 180) / Math.PI;
  return ((h % 360) + 360) % 360;
}

/** Magnetic heading = true heading − declination. */
export function magneticHeadingOf(r: M3, dirDevice: V3, declinationDeg: number): number | null {
  const t = trueHeadingOf(r, dirDevice);
  return t === null ? null : (((t - declinationDeg) % 360) + 360) % 360;
}

/**
 * Smallest absolute difference of two headings, degrees. A missing heading (null, or anything
 * not finite) is an infinite error: it never passes a bound, and never counts as covered.
 */
export function headingError(a: number | null, b: number): number {
  if (a === null || !Number.isFinite(a)) return Infinity;
  return Math.abs(((((a - b) % 360) + 540) % 360) - 180);
}

/** Deterministic PRNG (mulberry32) and a normal deviate, for noise that repeats run to run. */
export function rng(seed: number): { uniform: () => number; normal: () => number } {
  let a = seed >>> 0;
  const uniform = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  let spare: number | null = null;
  const normal = () => {
    if (spare !== null) {
      const s = spare;
      spare = null;
      return s;
    }
    let u = 0,
      v = 0;
    while (u === 0) u = uniform();
    v = uniform();
    const m = Math.sqrt(-2 * Math.log(u));
    spare = m * Math.sin(2 * Math.PI * v);
    return m * Math.cos(2 * Math.PI * v);
  };
  return { uniform, normal };
}

/**
 * The body rate (rad/s, device frame) of an attitude path at time t (s): ω = vee(Rᵀ·Ṙ), from
 * R(t − dt/2)ᵀ·R(t + dt/2) ≈ I + [ω]×·dt (centred, so it is the rate at t). What a perfect
 * gyroscope reads.
 */
export function bodyRate(rAt: (tS: number) => M3, tS: number, dtS: number): V3 {
  const a = rAt(tS - dtS / 2),
    b = rAt(tS + dtS / 2);
  const d = new Array(9).fill(0) as M3;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) d[i * 3 + j] += a[k * 3 + i] * b[k * 3 + j];
  return [(d[7] - d[5]) / (2 * dtS), (d[2] - d[6]) / (2 * dtS), (d[3] - d[1]) / (2 * dtS)];
}
