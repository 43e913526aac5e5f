/**
 * Tilt compensation: the heading of a reference direction from one magnetometer and one
 * accelerometer reading, both in the device frame (frames.ts).
 *
 * Two formulations, kept side by side so they can be compared and benchmarked:
 * - `tiltHeadingVector`: east = m × a, north = a × east (Android's getRotationMatrix, NXP's
 *   cross-product eCompass), heading = atan2(r·east, r·north). No Euler angles, so no gimbal
 *   lock: it is defined for every attitude in which the reference direction is not vertical.
 * - `tiltHeadingEuler`: AN4248 eq. 13, 15, 22 (roll φ, pitch θ, then the field de-rotated into
 *   the horizontal plane), applied in the NED-style pointing frame of the reference direction.
 *   Exact in the same cases, but its roll is undefined as the forward axis nears vertical, where
 *   noise in the accelerometer turns into large yaw errors.
 *
 * Neither allocates; neither throws; an attitude they cannot resolve sets `valid = false`.
 */
import { DEG_PER_RAD, atan2Deg360, clampUnit } from './angles';
import { type Axis, type ScreenAngleDeg, pointingFrame } from './frames';

export interface TiltSettings {
  /**
   * Smallest horizontal share of the reference direction (0..1) at which a heading is still
   * given: 0.1 means the direction may come within 5.7° of vertical.
   */
  minHorizontalShare: number;
  /** Smallest |m × a| / (|m| |a|): below it the field is parallel to gravity (near a magnetic pole). */
  minCrossShare: number;
}

export const defaultTiltSettings: Readonly<TiltSettings> = {
  minHorizontalShare: 0.1,
  minCrossShare: 0.05,
};

export interface TiltResult {
  /** Heading of the reference direction, degrees clockwise from magnetic north, [0, 360). */
  headingDeg: number;
  /** Whether `headingDeg` is meaningful. */
  valid: boolean;
  /** Horizontal share of the reference direction, 0 (vertical) .. 1 (level). */
  horizontalShare: number;
  /** Angle between the screen normal (+z) and up, degrees: 0 flat screen up, 90 upright, 180 screen down. */
  tiltDeg: number;
  /** Dip of the field below the horizontal, degrees (positive down, as the WMM's inclination). */
  dipDeg: number;
  /** |m| in µT. */
  fieldUt: number;
  /** Horizontal component of the field, µT. */
  horizontalFieldUt: number;
}

export function createTiltResult(): TiltResult {
  return { headingDeg: 0, valid: false, horizontalShare: 0, tiltDeg: 0, dipDeg: 0, fieldUt: 0, horizontalFieldUt: 0 };
}

const frame = new Float64Array(9);

function invalid(out: TiltResult): TiltResult {
  out.valid = false;
  out.headingDeg = 0;
  return out;
}

/** Fills the parts of the result that both formulations share; returns |a|, or 0 when degenerate. */
function fillCommon(out: TiltResult, magUt: ArrayLike<number>, accMs2: ArrayLike<number>): number {
  const mx = magUt[0],
    my = magUt[1],
    mz = magUt[2];
  const ax = accMs2[0],
    ay = accMs2[1],
    az = accMs2[2];
  const aNorm = Math.sqrt(ax * ax + ay * ay + az * az);
  const mNorm = Math.sqrt(mx * mx + my * my + mz * mz);
  out.fieldUt = Number.isFinite(mNorm) ? mNorm : 0;
  if (!(aNorm > 0) || !(mNorm > 0) || !Number.isFinite(aNorm) || !Number.isFinite(mNorm)) {
    out.tiltDeg = 0;
    out.dipDeg = 0;
    out.horizontalFieldUt = 0;
    out.horizontalShare = 0;
    return 0;
  }
  out.tiltDeg = Math.acos(clampUnit(az / aNorm)) * DEG_PER_RAD;
  const sinDip = -(mx * ax + my * ay + mz * az) / (mNorm * aNorm);
  out.dipDeg = Math.asin(clampUnit(sinDip)) * DEG_PER_RAD;
  out.horizontalFieldUt = mNorm * Math.sqrt(Math.max(0, 1 - sinDip * sinDip));
  return aNorm;
}

/**
 * Vector form. `magUt` calibrated field (µT) and `accMs2` specific force (m/s², up when at rest),
 * both device frame.
 */
export function tiltHeadingVector(
  out: TiltResult,
  magUt: ArrayLike<number>,
  accMs2: ArrayLike<number>,
  axis: Axis,
  screenAngleDeg: ScreenAngleDeg,
  settings: Readonly<TiltSettings> = defaultTiltSettings,
): TiltResult {
  const aNorm = fillCommon(out, magUt, accMs2);
  if (aNorm === 0) return invalid(out);
  const mx = magUt[0],
    my = magUt[1],
    mz = magUt[2];
  const ax = accMs2[0] / aNorm,
    ay = accMs2[1] / aNorm,
    az = accMs2[2] / aNorm;
  // east = m × â
  let ex = my * az - mz * ay;
  let ey = mz * ax - mx * az;
  let ez = mx * ay - my * ax;
  const eNorm = Math.sqrt(ex * ex + ey * ey + ez * ez);
  pointingFrame(frame, axis, screenAngleDeg);
  const fx = frame[0],
    fy = frame[1],
    fz = frame[2];
  if (!(eNorm > settings.minCrossShare * out.fieldUt)) {
    // The direction's horizontal share does not need the field (|f|² − (f·â)²): with it known, a
    // field along gravity is told apart from a direction pointing at the sky.
    const fa = fx * ax + fy * ay + fz * az;
    out.horizontalShare = Math.sqrt(Math.max(0, 1 - fa * fa));
    return invalid(out);
  }
  ex /= eNorm;
  ey /= eNorm;
  ez /= eNorm;
  // north = â × east (unit, since â ⟂ east)
  const nx = ay * ez - az * ey;
  const ny = az * ex - ax * ez;
  const nz = ax * ey - ay * ex;
  const fe = fx * ex + fy * ey + fz * ez;
  const fn = fx * nx + fy * ny + fz * nz;
  out.horizontalShare = Math.sqrt(fe * fe + fn * fn);
  if (!(out.horizontalShare >= settings.minHorizontalShare)) return invalid(out);
  out.headingDeg = atan2Deg360(fe, fn);
  out.valid = true;
  return out;
}

/** AN4248 Euler form, same inputs and outputs as `tiltHeadingVector`. */
export function tiltHeadingEuler(
  out: TiltResult,
  magUt: ArrayLike<number>,
  accMs2: ArrayLike<number>,
  axis: Axis,
  screenAngleDeg: ScreenAngleDeg,
  settings: Readonly<TiltSettings> = defaultTiltSettings,
): TiltResult {
  const aNorm = fillCommon(out, magUt, accMs2);
  if (aNorm === 0) return invalid(out);
  pointingFrame(frame, axis, screenAngleDeg);
  const mx = magUt[0],
    my = magUt[1],
    mz = magUt[2];
  const ax = accMs2[0],
    ay = accMs2[1],
    az = accMs2[2];
  // AN4248 wants G pointing at the Earth in a NED body frame (x forward, y right, z down):
  // gravity is −a, so G = −(a·forward, a·right, a·down); B = (m·forward, m·right, m·down).
  const gx = -(ax * frame[0] + ay * frame[1] + az * frame[2]);
  const gy = -(ax * frame[3] + ay * frame[4] + az * frame[5]);
  const gz = -(ax * frame[6] + ay * frame[7] + az * frame[8]);
  const bx = mx * frame[0] + my * frame[1] + mz * frame[2];
  const by = mx * frame[3] + my * frame[4] + mz * frame[5];
  const bz = mx * frame[6] + my * frame[7] + mz * frame[8];
  const gyz = Math.sqrt(gy * gy + gz * gz);
  out.horizontalShare = gyz / aNorm;
  // Roll is undefined when the forward axis is vertical: AN4248's dead angle.
  if (!(out.horizontalShare >= settings.minHorizontalShare)) return invalid(out);
  const phi = Math.atan2(gy, gz); // eq. 13
  const sinPhi = Math.sin(phi),
    cosPhi = Math.cos(phi);
  const theta = Math.atan(-gx / (gy * sinPhi + gz * cosPhi)); // eq. 15; denominator = gyz > 0
  const sinTheta = Math.sin(theta),
    cosTheta = Math.cos(theta);
  const bfx = bx * cosTheta + by * sinTheta * sinPhi + bz * sinTheta * cosPhi; // eq. 19
  const bfy = bz * sinPhi - by * cosPhi;
  if (!(Math.sqrt(bfx * bfx + bfy * bfy) > settings.minCrossShare * out.fieldUt)) return invalid(out);
  out.headingDeg = atan2Deg360(bfy, bfx); // eq. 22
  out.valid = true;
  return out;
}
