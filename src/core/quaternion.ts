/**
 * Attitude quaternions, one home for the core: q = [x, y, z, w] rotates device-frame vectors
 * into the world frame ENU (x east, y north, z up), Hamilton convention, as the W3C orientation
 * sensors and gl-matrix both use. The arithmetic is gl-matrix's (double precision here, because
 * every array is a Float64Array); this file adds the compass's own operations on top, with
 * out-parameters and nothing allocated.
 */
import { quat } from 'gl-matrix';

const colMajor = new Float64Array(9);
const step = new Float64Array(4);

/**
 * Up and north (unit vectors, device frame) of an attitude: v_device = Rᵀ·v_world, so up is R's
 * third row and north its second. `q` must be a unit quaternion.
 */
export function upNorthOfQuaternion(outUp: Float64Array, outNorth: Float64Array, q: ArrayLike<number>): void {
  const x = q[0],
    y = q[1],
    z = q[2],
    w = q[3];
  outUp[0] = 2 * (x * z - w * y);
  outUp[1] = 2 * (y * z + w * x);
  outUp[2] = 1 - 2 * (x * x + y * y);
  outNorth[0] = 2 * (x * y + w * z);
  outNorth[1] = 1 - 2 * (x * x + z * z);
  outNorth[2] = 2 * (y * z - w * x);
}

/**
 * The attitude whose world axes, seen from the device, are east, north and up (unit, orthogonal,
 * right-handed; the rows of R). gl-matrix reads its matrices column by column, so R goes in as Rᵀ's rows.
 */
export function quaternionFromAxes(out: Float64Array, east: ArrayLike<number>, north: ArrayLike<number>, up: ArrayLike<number>): Float64Array {
  const m = colMajor;
  m[0] = east[0];
  m[1] = north[0];
  m[2] = up[0];
  m[3] = east[1];
  m[4] = north[1];
  m[5] = up[1];
  m[6] = east[2];
  m[7] = north[2];
  m[8] = up[2];
  quat.fromMat3(out, m);
  return quat.normalize(out, out) as Float64Array;
}

/** q ← q ⊗ exp(ω·dt / 2): a turn about the device's own axes (body rates ω, rad/s, for dt s). */
export function turnByBodyRate(q: Float64Array, wx: number, wy: number, wz: number, dtS: number): void {
  const rate = Math.sqrt(wx * wx + wy * wy + wz * wz);
  const angle = rate * dtS;
  if (!(angle > 0)) return;
  const h = Math.sin(angle / 2) / rate;
  step[0] = wx * h;
  step[1] = wy * h;
  step[2] = wz * h;
  step[3] = Math.cos(angle / 2);
  quat.multiply(q, q, step);
  quat.normalize(q, q);
}

/**
 * q ← exp(θ / 2) ⊗ q: a small rotation θ = t[0..2] (rad, world frame axes), the error-state
 * correction. An array, not three numbers: numbers passed to a call that is not inlined are heap
 * numbers allocated, on every reading.
 */
export function turnInWorld(q: Float64Array, t: ArrayLike<number>): void {
  const tx = t[0],
    ty = t[1],
    tz = t[2];
  const angle = Math.sqrt(tx * tx + ty * ty + tz * tz);
  if (!(angle > 0)) return;
  const h = Math.sin(angle / 2) / angle;
  step[0] = tx * h;
  step[1] = ty * h;
  step[2] = tz * h;
  step[3] = Math.cos(angle / 2);
  quat.multiply(q, step, q);
  quat.normalize(q, q);
}

/** Writes R(q), row-major (device → world), into out. */
export function rotationMatrix(out: Float64Array, q: ArrayLike<number>): Float64Array {
  const x = q[0],
    y = q[1],
    z = q[2],
    w = q[3];
  out[0] = 1 - 2 * (y * y + z * z);
  out[1] = 2 * (x * y - w * z);
  out[2] = 2 * (x * z + w * y);
  out[3] = 2 * (x * y + w * z);
  out[4] = 1 - 2 * (x * x + z * z);
  out[5] = 2 * (y * z - w * x);
  out[6] = 2 * (x * z - w * y);
  out[7] = 2 * (y * z + w * x);
  out[8] = 1 - 2 * (x * x + y * y);
  return out;
}
