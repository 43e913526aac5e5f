/**
 * Gyroscope fusion: an error-state ("multiplicative") Kalman filter on the attitude and the
 * gyroscope's bias, the shape of spacecraft attitude filters (Markley's MEKF) with the
 * measurements of a phone compass.
 *
 * - The gyroscope turns the attitude between readings (rates minus the estimated bias) and grows
 *   its uncertainty: angle random walk, plus a share of the rate for scale-factor and timing
 *   errors, so a fast swing leaves the heading less certain than a still hand.
 * - "Up" (the accelerometer's direction, or a platform's fused up) corrects the tilt. Its noise is
 *   the host's to set from how hard the phone is being shaken, the same for every reading of a
 *   stretch: weighting readings one by one by |a| ≈ g would prefer the moments of an arm swing
 *   whose direction is wrong (the running walks), while all of them together average to up.
 * - A heading (the magnetometer's horizontal field, or a platform's north) corrects the heading
 *   and the bias, never the tilt: a bent field can cost heading, not tilt.
 * - The bias is learned from whatever the corrections say, moving or not: a phone that is
 *   walked never rests. It starts believed small (operating systems remove most of it) and is
 *   bounded, so a start-up correction is taken as an error of the attitude, not of the gyroscope;
 *   and when the phone lies still its gyroscope reads the bias itself (a zero-rate update).
 *
 * The error is a small rotation in the world frame (x east, y magnetic north, z up), so its z part
 * is the heading error and `P[2][2]` its variance: the stated accuracy and the gates read it, and
 * it grows while the field is not trusted, which is what bounds a ride-through.
 * q rotates the device frame into ENU (magnetic north), [x, y, z, w]. Nothing here allocates;
 * non-finite input is ignored.
 */
import { quaternionFromAxes, rotationMatrix, turnByBodyRate, turnInWorld, upNorthOfQuaternion } from './quaternion';

export interface AttitudeSettings {
  /** The gyroscope's angle random walk, rad/√s. */
  gyroNoiseRadPerSqrtS: number;
  /** Share of the turn rate taken as uncertain (scale factor, axis misalignment, timing between streams). */
  gyroRateShare: number;
  /** How fast the bias may wander, rad/s/√s. */
  biasWalkRadSPerSqrtS: number;
  /** The bias believed at the start, 1σ, rad/s: OS-compensated gyroscopes keep a few tenths of °/s. */
  initialBiasSdRadS: number;
  /** The bias estimate's bound, rad/s. */
  maxBiasRadS: number;
  /** Uncertainty of a fresh attitude (from one accelerometer and one field reading), rad. */
  initialTiltSdRad: number;
  initialHeadingSdRad: number;
  /** Gyroscope readings further apart than this are a gap: no integration across it, s. */
  maxGyroGapS: number;
  /**
   * After a start or a heading reset the corrections are the attitude settling, not the
   * gyroscope drifting: the bias learns nothing from them for this long, s.
   */
  biasSettleS: number;
  /**
   * A correction larger than this many σ of what the filter expected is the attitude being put
   * right (a realignment, a start from a bent field), not the gyroscope drifting: the bias learns
   * nothing from it. A real drift shows as a steady, small innovation.
   */
  biasInnovationSigmas: number;
}

export const defaultAttitudeSettings: Readonly<AttitudeSettings> = {
  gyroNoiseRadPerSqrtS: 0.003,
  gyroRateShare: 0.01,
  biasWalkRadSPerSqrtS: 1e-4,
  initialBiasSdRadS: 0.005,
  maxBiasRadS: 0.06,
  initialTiltSdRad: 0.05,
  initialHeadingSdRad: 0.5,
  maxGyroGapS: 0.2,
  biasSettleS: 5,
  biasInnovationSigmas: 2,
};

/** Error-state size: attitude (3, world frame) and gyroscope bias (3, device frame). */
const N = 6;

export interface AttitudeState {
  readonly settings: AttitudeSettings;
  /** device → ENU (magnetic north), [x, y, z, w] */
  q: Float64Array;
  /** Whether q holds an attitude yet, and since when. */
  ready: boolean;
  readySinceTMs: number;
  biasRadS: Float64Array;
  /** Error covariance, row-major 6×6: [θ east, θ north, θ up (heading), bias x, y, z]. */
  P: Float64Array;
  lastGyroTMs: number;
  /** The bias learns from corrections only from this time on, ms. */
  biasLearnFromTMs: number;
  /** Scratch, so that no update allocates. */
  readonly r: Float64Array;
  readonly ph: Float64Array;
  readonly k: Float64Array;
  readonly h: Float64Array;
  readonly v: Float64Array;
  /** The measurement and its variance for scalarUpdate. */
  readonly yr: Float64Array;
}

export function createAttitude(settings: Partial<AttitudeSettings> = {}): AttitudeState {
  return {
    settings: { ...defaultAttitudeSettings, ...settings },
    q: new Float64Array([0, 0, 0, 1]),
    ready: false,
    readySinceTMs: Infinity,
    biasRadS: new Float64Array(3),
    P: new Float64Array(N * N),
    lastGyroTMs: -Infinity,
    biasLearnFromTMs: Infinity,
    r: new Float64Array(9),
    ph: new Float64Array(N),
    k: new Float64Array(N),
    h: new Float64Array(N),
    v: new Float64Array(3),
    yr: new Float64Array(2),
  };
}

/** Forgets the attitude (not the bias: the gyroscope is the same one). */
export function resetAttitude(s: AttitudeState): void {
  s.ready = false;
  s.readySinceTMs = Infinity;
  s.lastGyroTMs = -Infinity;
}

/** Copies one filter's whole state into another (snapshots for re-processing). */
export function copyAttitude(dst: AttitudeState, src: AttitudeState): void {
  dst.q.set(src.q);
  dst.biasRadS.set(src.biasRadS);
  dst.P.set(src.P);
  dst.ready = src.ready;
  dst.readySinceTMs = src.readySinceTMs;
  dst.lastGyroTMs = src.lastGyroTMs;
  dst.biasLearnFromTMs = src.biasLearnFromTMs;
}

/**
 * Starts from up (a still accelerometer) and a vector whose horizontal part points to magnetic
 * north (the field, or a platform's north): east = v × up, north = up × east, both device frame.
 * Returns false when they are parallel or zero.
 */
export function initAttitude(s: AttitudeState, tMs: number, ax: number, ay: number, az: number, mx: number, my: number, mz: number): boolean {
  const an = Math.sqrt(ax * ax + ay * ay + az * az);
  if (!(an > 0) || !Number.isFinite(an + mx + my + mz)) return false;
  const ux = ax / an,
    uy = ay / an,
    uz = az / an;
  let ex = my * uz - mz * uy,
    ey = mz * ux - mx * uz,
    ez = mx * uy - my * ux;
  const en = Math.sqrt(ex * ex + ey * ey + ez * ez);
  if (!(en > 1e-9)) return false;
  ex /= en;
  ey /= en;
  ez /= en;
  const r = s.r;
  r[0] = ex;
  r[1] = ey;
  r[2] = ez;
  r[3] = uy * ez - uz * ey;
  r[4] = uz * ex - ux * ez;
  r[5] = ux * ey - uy * ex;
  r[6] = ux;
  r[7] = uy;
  r[8] = uz;
  quaternionFromAxes(s.q, r.subarray(0, 3), r.subarray(3, 6), r.subarray(6, 9));
  const st = s.settings,
    P = s.P;
  // A restart (a gap, a clock reset) keeps what was learned of the bias: it is the same gyroscope.
  const b0 = P[3 * N + 3],
    b1 = P[4 * N + 4],
    b2 = P[5 * N + 5];
  P.fill(0);
  P[0] = P[N + 1] = st.initialTiltSdRad ** 2;
  P[2 * N + 2] = st.initialHeadingSdRad ** 2;
  const init = st.initialBiasSdRadS ** 2;
  P[3 * N + 3] = b0 > 0 ? Math.min(b0, init) : init;
  P[4 * N + 4] = b1 > 0 ? Math.min(b1, init) : init;
  P[5 * N + 5] = b2 > 0 ? Math.min(b2, init) : init;
  s.ready = true;
  s.readySinceTMs = tMs;
  s.biasLearnFromTMs = tMs + st.biasSettleS * 1000;
  return true;
}

/** A gyroscope reading, rad/s, device frame: turns the attitude and grows its uncertainty. */
export function gyroUpdate(s: AttitudeState, tMs: number, gx: number, gy: number, gz: number): void {
  if (!Number.isFinite(gx + gy + gz + tMs)) return;
  const dtS = (tMs - s.lastGyroTMs) / 1000;
  s.lastGyroTMs = tMs;
  if (!s.ready || !(dtS > 0) || dtS > s.settings.maxGyroGapS) return;
  const b = s.biasRadS;
  const wx = gx - b[0],
    wy = gy - b[1],
    wz = gz - b[2];
  turnByBodyRate(s.q, wx, wy, wz, dtS);
  // P ← F P Fᵀ + Q with F = [[I, −R·dt], [0, I]]: a bias error turns the attitude error.
  const R = rotationMatrix(s.r, s.q),
    P = s.P;
  for (let j = 0; j < N; j++) {
    const a = P[3 * N + j],
      c = P[4 * N + j],
      d = P[5 * N + j];
    for (let i = 0; i < 3; i++) P[i * N + j] -= dtS * (R[i * 3] * a + R[i * 3 + 1] * c + R[i * 3 + 2] * d);
  }
  for (let i = 0; i < N; i++) {
    const a = P[i * N + 3],
      c = P[i * N + 4],
      d = P[i * N + 5];
    for (let j = 0; j < 3; j++) P[i * N + j] -= dtS * (R[j * 3] * a + R[j * 3 + 1] * c + R[j * 3 + 2] * d);
  }
  const st = s.settings;
  const rateShare = st.gyroRateShare * Math.sqrt(wx * wx + wy * wy + wz * wz);
  const qTheta = (st.gyroNoiseRadPerSqrtS ** 2 + rateShare * rateShare) * dtS;
  const qBias = st.biasWalkRadSPerSqrtS ** 2 * dtS;
  for (let i = 0; i < 3; i++) {
    P[i * N + i] += qTheta;
    P[(i + 3) * N + i + 3] += qBias;
  }
}

const MASK_TILT = new Float64Array([1, 1, 1, 1, 1, 1]);
const MASK_TILT_SETTLING = new Float64Array([1, 1, 1, 0, 0, 0]);
const MASK_HEADING = new Float64Array([0, 0, 1, 1, 1, 1]);
const MASK_HEADING_SETTLING = new Float64Array([0, 0, 1, 0, 0, 0]);

/** The next scalar update's measurement y and its variance r, in the scratch scalarUpdate reads. */
function measure(s: AttitudeState, y: number, r: number): void {
  s.yr[0] = y;
  s.yr[1] = r;
}

/**
 * One scalar measurement y = h·δx + noise (variance `r`), with the gain limited to the states in
 * `mask` (1 corrects, 0 does not). The covariance update is Joseph's, valid for any gain, in its
 * O(n²) form for one scalar: P ← P − k·phᵀ − ph·kᵀ + S·k·kᵀ.
 */
function scalarUpdate(s: AttitudeState, mask: Float64Array): void {
  // y and r from the scratch (measure()): numbers passed to a call that is not inlined are heap numbers allocated.
  const y = s.yr[0],
    r = s.yr[1];
  const P = s.P,
    h = s.h,
    ph = s.ph,
    k = s.k;
  let S = r;
  for (let i = 0; i < N; i++) {
    let acc = 0;
    for (let j = 0; j < N; j++) acc += P[i * N + j] * h[j];
    ph[i] = acc;
    S += h[i] * acc;
  }
  if (!(S > 0)) return;
  for (let i = 0; i < N; i++) k[i] = (ph[i] / S) * mask[i];
  for (let i = 0; i < N; i++) {
    for (let j = 0; j < N; j++) P[i * N + j] += S * k[i] * k[j] - k[i] * ph[j] - ph[i] * k[j];
  }
  const turn = s.v;
  for (let i = 0; i < 3; i++) turn[i] = k[i] * y;
  turnInWorld(s.q, turn);
  const b = s.biasRadS,
    max = s.settings.maxBiasRadS;
  for (let i = 0; i < 3; i++) b[i] = Math.max(-max, Math.min(max, b[i] + k[3 + i] * y));
}

/**
 * "Up" measured (unit or not; device frame): the accelerometer's specific force, or a platform's
 * up. `sigmaRad` is its direction noise, 1σ. In the world frame it should be +z; what is left
 * over, (u_x, u_y), is (−θ_north, θ_east) to first order.
 */
export function tiltUpdate(s: AttitudeState, tMs: number, ux: number, uy: number, uz: number, sigmaRad: number): void {
  const n = Math.sqrt(ux * ux + uy * uy + uz * uz);
  if (!s.ready || !(n > 0) || !Number.isFinite(n) || !(sigmaRad > 0)) return;
  const mask = tMs >= s.biasLearnFromTMs ? MASK_TILT : MASK_TILT_SETTLING;
  const R = rotationMatrix(s.r, s.q);
  const wx = (R[0] * ux + R[1] * uy + R[2] * uz) / n;
  const r = sigmaRad * sigmaRad,
    h = s.h;
  h.fill(0);
  h[1] = -1;
  measure(s, wx, r);
  scalarUpdate(s, mask);
  h.fill(0);
  h[0] = 1;
  // The first update turned the attitude; the second residual is read afresh.
  const R2 = rotationMatrix(s.r, s.q);
  measure(s, (R2[3] * ux + R2[4] * uy + R2[5] * uz) / n, r);
  scalarUpdate(s, mask);
}

/**
 * What an "up" measurement leaves over in the world frame, (u_east, u_north) of the measured up
 * turned by the estimate: zero when the tilt is right and the phone is not accelerating. Written
 * into out[0..1]; false before there is an attitude.
 */
export function tiltResidual(s: AttitudeState, ux: number, uy: number, uz: number, out: Float64Array): boolean {
  const n = Math.sqrt(ux * ux + uy * uy + uz * uz);
  if (!s.ready || !(n > 0) || !Number.isFinite(n)) return false;
  const R = rotationMatrix(s.r, s.q);
  out[0] = (R[0] * ux + R[1] * uy + R[2] * uz) / n;
  out[1] = (R[3] * ux + R[4] * uy + R[5] * uz) / n;
  return true;
}

/** What a heading measurement says before it is used: the gates judge it, then `headingUpdate` applies it. */
export interface HeadingInnovation {
  /** How far (rad, clockwise seen from above) the measurement's north lies from the estimate's. */
  innovationRad: number;
  /** tan of the measured vector's dip below the horizontal: a tilt error about north bends its heading by this much. */
  tanDip: number;
  /** The variance the estimate's own uncertainty gives the innovation, rad². */
  predictedVarRad2: number;
  /** The measured vector's horizontal part in the world frame, in its own units (µT for the field). */
  horizontal: number;
  /** Its vertical part, positive up. */
  vertical: number;
}

export function createHeadingInnovation(): HeadingInnovation {
  return { innovationRad: 0, tanDip: 0, predictedVarRad2: 0, horizontal: 0, vertical: 0 };
}

/**
 * The heading innovation of a device-frame vector whose horizontal part points to magnetic north
 * (a calibrated field reading, or a platform's north). Returns false before there is an attitude
 * or when the vector has no horizontal part.
 */
export function headingInnovation(s: AttitudeState, vx: number, vy: number, vz: number, out: HeadingInnovation): boolean {
  if (!s.ready || !Number.isFinite(vx + vy + vz)) return false;
  const R = rotationMatrix(s.r, s.q);
  const wx = R[0] * vx + R[1] * vy + R[2] * vz,
    wy = R[3] * vx + R[4] * vy + R[5] * vz,
    wz = R[6] * vx + R[7] * vy + R[8] * vz;
  const hz = Math.sqrt(wx * wx + wy * wy);
  if (!(hz > 1e-9)) return false;
  out.innovationRad = Math.atan2(wx, wy);
  out.tanDip = -wz / hz;
  out.horizontal = hz;
  out.vertical = wz;
  const P = s.P,
    t = out.tanDip;
  out.predictedVarRad2 = P[2 * N + 2] + 2 * t * P[N + 2] + t * t * P[N + 1];
  return true;
}

/**
 * Applies a heading measurement judged fit (its own noise `sigmaRad`, 1σ): heading and bias only.
 * `learnBias` false keeps the bias out of it: the host knows when the heading is still being put
 * right (a start, a realignment) rather than tracked, and a correction then says nothing about
 * the gyroscope.
 */
export function headingUpdate(s: AttitudeState, tMs: number, m: HeadingInnovation, sigmaRad: number, learnBias = true): void {
  if (!s.ready || !(sigmaRad > 0)) return;
  const h = s.h;
  h.fill(0);
  h[1] = m.tanDip;
  h[2] = 1;
  const expected = Math.sqrt(m.predictedVarRad2 + sigmaRad * sigmaRad);
  const learn = learnBias && tMs >= s.biasLearnFromTMs && Math.abs(m.innovationRad) <= s.settings.biasInnovationSigmas * expected;
  measure(s, m.innovationRad, sigmaRad * sigmaRad);
  scalarUpdate(s, learn ? MASK_HEADING : MASK_HEADING_SETTLING);
}

/**
 * Widens the heading's uncertainty to at least `sdRad` (a heading found to be wrong: let the field
 * reset it); the settling that follows teaches the bias nothing.
 */
export function loosenHeading(s: AttitudeState, tMs: number, sdRad: number): void {
  const P = s.P,
    v = sdRad * sdRad;
  s.biasLearnFromTMs = Math.max(s.biasLearnFromTMs, tMs + s.settings.biasSettleS * 1000);
  if (P[2 * N + 2] >= v) return;
  // Forget the heading's correlations with the rest: what is known of it is now nothing.
  for (let i = 0; i < N; i++) {
    P[2 * N + i] = 0;
    P[i * N + 2] = 0;
  }
  P[2 * N + 2] = v;
}

/** 1σ of the heading (rotation about the vertical), rad. */
export function headingSdRad(s: AttitudeState): number {
  return Math.sqrt(Math.max(0, s.P[2 * N + 2]));
}

/** 1σ of the tilt (the larger of the two horizontal axes), rad. */
export function tiltSdRad(s: AttitudeState): number {
  return Math.sqrt(Math.max(0, s.P[0], s.P[N + 1]));
}

/**
 * The phone is still (stillness.ts): the gyroscope's reading is its bias, measured directly with
 * noise `sigmaRadS` (a zero-rate update). Corrects the bias, and through what it is known to have
 * done to the attitude, the attitude a little.
 */
export function zeroRateUpdate(s: AttitudeState, gx: number, gy: number, gz: number, sigmaRadS: number): void {
  if (!s.ready || !Number.isFinite(gx + gy + gz) || !(sigmaRadS > 0)) return;
  const h = s.h,
    b = s.biasRadS,
    r = sigmaRadS * sigmaRadS;
  h.fill(0);
  h[3] = 1;
  measure(s, gx - b[0], r);
  scalarUpdate(s, MASK_TILT);
  h.fill(0);
  h[4] = 1;
  measure(s, gy - b[1], r);
  scalarUpdate(s, MASK_TILT);
  h.fill(0);
  h[5] = 1;
  measure(s, gz - b[2], r);
  scalarUpdate(s, MASK_TILT);
}

/** Up and magnetic north (unit, device frame) of the attitude. */
export function attitudeUpNorth(s: AttitudeState, outUp: Float64Array, outNorth: Float64Array): void {
  upNorthOfQuaternion(outUp, outNorth, s.q);
}
