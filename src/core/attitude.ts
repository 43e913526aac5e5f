/**
 * Gyroscope fusion: a complementary quaternion attitude filter (the shape of Mahony's and
 * x-io Fusion's, with the corrections applied as explicit small rotations in the world frame).
 *
 * - The gyroscope turns the attitude between readings (body rates, bias removed).
 * - The accelerometer pulls "up" towards the measured specific force, about a horizontal axis
 *   only, so it never moves the heading; readings far from 1 g (a step, a bump) are not used.
 * - The magnetometer pulls the heading towards magnetic north, about the vertical only, so it
 *   never tilts the attitude: a disturbed field can cost heading, never tilt.
 * - While the phone is still, the gyroscope's bias is learned.
 *
 * q rotates the device frame into ENU (x east, y magnetic north, z up), [x, y, z, w].
 * Nothing here allocates; non-finite input is ignored.
 */

export interface AttitudeSettings {
  /** Time constant of the pull towards the accelerometer's up, s. */
  tiltTimeConstantS: number;
  /** Time constant of the pull towards magnetic north, s. */
  headingTimeConstantS: number;
  /** Accelerometer readings further than this share from 1 g do not correct the tilt. */
  accelRejectShare: number;
  /**
   * Still: the gyroscope below this (rad/s, above any plausible bias), the accelerometer within
   * `stillAccelShare` of 1 g, and the magnetometer's direction within `stillMagDeg` (a slow turn
   * about the vertical moves the field, not the accelerometer) ...
   */
  stillRateRadS: number;
  stillAccelShare: number;
  stillMagDeg: number;
  /** ... for this long, s, before the bias is learned. */
  stillForS: number;
  /** Time constant of the bias estimate while still, s. */
  biasTimeConstantS: number;
  /** Gyro readings further apart than this are a gap: no integration across it, s. */
  maxGyroGapS: number;
}

export const defaultAttitudeSettings: Readonly<AttitudeSettings> = {
  tiltTimeConstantS: 1,
  headingTimeConstantS: 5,
  accelRejectShare: 0.15,
  stillRateRadS: 0.02,
  stillAccelShare: 0.03,
  stillMagDeg: 0.75,
  stillForS: 3,
  biasTimeConstantS: 2,
  maxGyroGapS: 0.2,
};

const G = 9.80665;
const DEG = Math.PI / 180;

export interface AttitudeState {
  readonly settings: AttitudeSettings;
  /** device → ENU, [x, y, z, w] */
  q: Float64Array;
  /** Whether q holds an attitude yet, and since when. */
  ready: boolean;
  readySinceTMs: number;
  biasRadS: Float64Array;
  lastGyroTMs: number;
  lastAccelTMs: number;
  lastMagTMs: number;
  stillSinceTMs: number;
  /** |a| of the last accelerometer reading, m/s². */
  accelNorm: number;
  /** The field direction (unit, device frame) the phone has held since `magStillSinceTMs`. */
  magRef: Float64Array;
  /** The field direction, low-passed (τ 0.5 s) so that noise does not look like motion. */
  magLp: Float64Array;
  magStillSinceTMs: number;
  magNoteTMs: number;
}

export function createAttitude(settings: Partial<AttitudeSettings> = {}): AttitudeState {
  return {
    settings: { ...defaultAttitudeSettings, ...settings },
    q: new Float64Array([0, 0, 0, 1]), ready: false, readySinceTMs: Infinity, biasRadS: new Float64Array(3),
    lastGyroTMs: -Infinity, lastAccelTMs: -Infinity, lastMagTMs: -Infinity, stillSinceTMs: Infinity, accelNorm: G,
    magRef: new Float64Array(3), magLp: new Float64Array(3), magStillSinceTMs: Infinity, magNoteTMs: -Infinity,
  };
}

export function resetAttitude(s: AttitudeState): void {
  s.ready = false;
  s.lastGyroTMs = s.lastAccelTMs = s.lastMagTMs = -Infinity;
  s.stillSinceTMs = Infinity;
}

function normalise(q: Float64Array): void {
  const n = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0)) { q[0] = q[1] = q[2] = 0; q[3] = 1; return; }
  q[0] /= n; q[1] /= n; q[2] /= n; q[3] /= n;
}

/** q ← r ⊗ q for r = [rx, ry, rz, rw] (a rotation in the world frame). */
function preMultiply(q: Float64Array, rx: number, ry: number, rz: number, rw: number): void {
  const x = q[0], y = q[1], z = q[2], w = q[3];
  q[0] = rw * x + rx * w + ry * z - rz * y;
  q[1] = rw * y - rx * z + ry * w + rz * x;
  q[2] = rw * z + rx * y - ry * x + rz * w;
  q[3] = rw * w - rx * x - ry * y - rz * z;
  normalise(q);
}

/** v_world = R(q) · v_device, written into out. */
export function rotateToWorld(out: Float64Array, q: ArrayLike<number>, vx: number, vy: number, vz: number): void {
  const x = q[0], y = q[1], z = q[2], w = q[3];
  // t = 2 q_v × v; v' = v + w t + q_v × t
  const tx = 2 * (y * vz - z * vy), ty = 2 * (z * vx - x * vz), tz = 2 * (x * vy - y * vx);
  out[0] = vx + w * tx + (y * tz - z * ty);
  out[1] = vy + w * ty + (z * tx - x * tz);
  out[2] = vz + w * tz + (x * ty - y * tx);
}

const tmp = new Float64Array(3);
const rows = new Float64Array(9);

/**
 * Starts from the accelerometer and magnetometer alone (the tilt compass's attitude):
 * up from a, east = m × up, north = up × east. Returns false when they are parallel or zero.
 */
export function initAttitude(s: AttitudeState, ax: number, ay: number, az: number, mx: number, my: number, mz: number): boolean {
  const an = Math.sqrt(ax * ax + ay * ay + az * az);
  if (!(an > 0)) return false;
  const ux = ax / an, uy = ay / an, uz = az / an;
  let ex = my * uz - mz * uy, ey = mz * ux - mx * uz, ez = mx * uy - my * ux;
  const en = Math.sqrt(ex * ex + ey * ey + ez * ez);
  if (!(en > 1e-9)) return false;
  ex /= en; ey /= en; ez /= en;
  const nx = uy * ez - uz * ey, ny = uz * ex - ux * ez, nz = ux * ey - uy * ex;
  // R's rows are the world axes in device coordinates: east, north, up.
  rows[0] = ex; rows[1] = ey; rows[2] = ez;
  rows[3] = nx; rows[4] = ny; rows[5] = nz;
  rows[6] = ux; rows[7] = uy; rows[8] = uz;
  matrixToQuaternion(s.q, rows);
  s.ready = true;
  s.readySinceTMs = s.lastAccelTMs;
  return true;
}

/** Shepperd's method, row-major rotation matrix → [x, y, z, w]. */
export function matrixToQuaternion(out: Float64Array, m: ArrayLike<number>): void {
  const tr = m[0] + m[4] + m[8];
  if (tr > 0) {
    const k = Math.sqrt(tr + 1) * 2;
    out[0] = (m[7] - m[5]) / k; out[1] = (m[2] - m[6]) / k; out[2] = (m[3] - m[1]) / k; out[3] = k / 4;
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const k = Math.sqrt(1 + m[0] - m[4] - m[8]) * 2;
    out[0] = k / 4; out[1] = (m[1] + m[3]) / k; out[2] = (m[2] + m[6]) / k; out[3] = (m[7] - m[5]) / k;
  } else if (m[4] > m[8]) {
    const k = Math.sqrt(1 + m[4] - m[0] - m[8]) * 2;
    out[0] = (m[1] + m[3]) / k; out[1] = k / 4; out[2] = (m[5] + m[7]) / k; out[3] = (m[2] - m[6]) / k;
  } else {
    const k = Math.sqrt(1 + m[8] - m[0] - m[4]) * 2;
    out[0] = (m[2] + m[6]) / k; out[1] = (m[5] + m[7]) / k; out[2] = k / 4; out[3] = (m[3] - m[1]) / k;
  }
  normalise(out);
}

/** A gyroscope reading, rad/s, device frame: turns the attitude by what happened since the last one. */
export function gyroUpdate(s: AttitudeState, tMs: number, gx: number, gy: number, gz: number): void {
  if (!Number.isFinite(gx + gy + gz + tMs)) return;
  const dtS = (tMs - s.lastGyroTMs) / 1000;
  s.lastGyroTMs = tMs;
  const b = s.biasRadS;
  const wx = gx - b[0], wy = gy - b[1], wz = gz - b[2];
  const rate = Math.sqrt(wx * wx + wy * wy + wz * wz);
  // Bias: learned only after the phone has been still for a while.
  const magStill = tMs - s.magNoteTMs < 500 && tMs - s.magStillSinceTMs > s.settings.stillForS * 1000;
  const still = magStill && rate < s.settings.stillRateRadS && Math.abs(s.accelNorm - G) < s.settings.stillAccelShare * G;
  if (!still) s.stillSinceTMs = Infinity;
  else if (s.stillSinceTMs === Infinity) s.stillSinceTMs = tMs;
  if (!(dtS > 0) || dtS > s.settings.maxGyroGapS) return;
  if (still && tMs - s.stillSinceTMs > s.settings.stillForS * 1000) {
    const k = 1 - Math.exp(-dtS / s.settings.biasTimeConstantS);
    b[0] += k * wx; b[1] += k * wy; b[2] += k * wz;
  }
  if (!s.ready) return;
  const angle = rate * dtS;
  if (angle === 0) return;
  const h = Math.sin(angle / 2) / rate;
  // Body rates: q ← q ⊗ Δq.
  const dx = wx * h, dy = wy * h, dz = wz * h, dw = Math.cos(angle / 2);
  const q = s.q, x = q[0], y = q[1], z = q[2], w = q[3];
  q[0] = w * dx + x * dw + y * dz - z * dy;
  q[1] = w * dy - x * dz + y * dw + z * dx;
  q[2] = w * dz + x * dy - y * dx + z * dw;
  q[3] = w * dw - x * dx - y * dy - z * dz;
  normalise(q);
}

/** An accelerometer reading, m/s² (specific force): pulls up towards it about a horizontal axis. */
export function accelUpdate(s: AttitudeState, tMs: number, ax: number, ay: number, az: number): void {
  const n = Math.sqrt(ax * ax + ay * ay + az * az);
  if (!(n > 0) || !Number.isFinite(tMs)) return;
  s.accelNorm = n;
  const dtS = Math.min(0.2, Math.max(0, (tMs - s.lastAccelTMs) / 1000));
  s.lastAccelTMs = tMs;
  if (!s.ready || Math.abs(n - G) > s.settings.accelRejectShare * G) return;
  rotateToWorld(tmp, s.q, ax / n, ay / n, az / n);
  // Rotate the measured up (in the world, by the estimate) towards +z: axis = up × z.
  const axX = tmp[1], axY = -tmp[0];
  const sinA = Math.sqrt(axX * axX + axY * axY);
  if (!(sinA > 1e-12)) return;
  const angle = Math.atan2(sinA, tmp[2]) * (1 - Math.exp(-dtS / s.settings.tiltTimeConstantS));
  const h = Math.sin(angle / 2) / sinA;
  preMultiply(s.q, axX * h, axY * h, 0, Math.cos(angle / 2));
}

/**
 * A calibrated magnetometer reading, µT: pulls the heading towards magnetic north about the
 * vertical by its innovation (`magInnovationDeg`, computed once by the caller, who also judges
 * it); null makes no correction (a distrusted field), while the reading still counts for the
 * stillness that the bias needs. `whole` turns it all the way (a heading that was never right).
 */
export function magUpdate(s: AttitudeState, tMs: number, mx: number, my: number, mz: number, innovationDeg: number | null, whole = false): void {
  if (!Number.isFinite(mx + my + mz + tMs)) return;
  noteMagDirection(s, tMs, mx, my, mz);
  const dtS = Math.min(0.5, Math.max(0, (tMs - s.lastMagTMs) / 1000));
  s.lastMagTMs = tMs;
  if (!s.ready || innovationDeg === null) return;
  // The field lies clockwise of the estimate's north by the innovation: turn the world that way.
  const angle = innovationDeg * DEG * (whole ? 1 : 1 - Math.exp(-dtS / s.settings.headingTimeConstantS));
  preMultiply(s.q, 0, 0, Math.sin(angle / 2), Math.cos(angle / 2));
}

/**
 * Tracks whether the field's horizontal direction in the device frame has held still (for the
 * bias). The horizontal part, because where the dip is steep the whole field barely moves when
 * the phone turns about the vertical (at 74° of dip, a turn of 1°/s moves it 0.27°/s), while its
 * horizontal part turns with the phone one for one.
 */
export function noteMagDirection(s: AttitudeState, tMs: number, mx: number, my: number, mz: number): void {
  let hx = mx, hy = my, hz = mz;
  if (s.ready) {
    const q = s.q, x = q[0], y = q[1], z = q[2], w = q[3];
    const ux = 2 * (x * z - w * y), uy = 2 * (y * z + w * x), uz = 1 - 2 * (x * x + y * y);
    const d = mx * ux + my * uy + mz * uz;
    hx -= d * ux; hy -= d * uy; hz -= d * uz;
  }
  const n = Math.sqrt(hx * hx + hy * hy + hz * hz);
  if (!(n > 0)) return;
  const dtS = (tMs - s.magNoteTMs) / 1000;
  s.magNoteTMs = tMs;
  const lp = s.magLp;
  const k = dtS > 0 && dtS < 1 ? 1 - Math.exp(-dtS / 0.5) : 1;
  lp[0] += k * (hx / n - lp[0]); lp[1] += k * (hy / n - lp[1]); lp[2] += k * (hz / n - lp[2]);
  const ln = Math.sqrt(lp[0] * lp[0] + lp[1] * lp[1] + lp[2] * lp[2]);
  if (!(ln > 0)) return;
  const r = s.magRef;
  const c = (lp[0] * r[0] + lp[1] * r[1] + lp[2] * r[2]) / ln;
  if (!(c > Math.cos(s.settings.stillMagDeg * DEG))) {
    r[0] = lp[0] / ln; r[1] = lp[1] / ln; r[2] = lp[2] / ln;
    s.magStillSinceTMs = tMs;
  }
}

/**
 * The heading innovation of a calibrated magnetometer reading: how far (degrees, clockwise) the
 * field says the heading is from where the gyroscope has carried it. Null before an attitude.
 */
export function magInnovationDeg(s: AttitudeState, mx: number, my: number, mz: number): number | null {
  if (!s.ready || !Number.isFinite(mx + my + mz)) return null;
  rotateToWorld(tmp, s.q, mx, my, mz);
  if (!(Math.sqrt(tmp[0] * tmp[0] + tmp[1] * tmp[1]) > 1e-9)) return null;
  return (Math.atan2(tmp[0], tmp[1]) * 180) / Math.PI;
}

/** Up and magnetic north (unit, device frame) of the attitude: Rᵀẑ and Rᵀŷ. */
export function attitudeUpNorth(s: AttitudeState, outUp: Float64Array, outNorth: Float64Array): void {
  const q = s.q, x = q[0], y = q[1], z = q[2], w = q[3];
  outUp[0] = 2 * (x * z - w * y); outUp[1] = 2 * (y * z + w * x); outUp[2] = 1 - 2 * (x * x + y * y);
  outNorth[0] = 2 * (x * y + w * z); outNorth[1] = 1 - 2 * (x * x + z * z); outNorth[2] = 2 * (y * z - w * x);
}
