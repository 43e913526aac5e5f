/**
 * Attitudes that the operating system has already fused (AbsoluteOrientationSensor,
 * `deviceorientationabsolute`), turned into the two device-frame vectors the tilt compass
 * works on: "up" (where a still accelerometer's reading points) and magnetic "north" (a
 * horizontal field). Feeding those to the same tilt code as raw readings means the reference
 * direction, the screen angle and the axis choice are one code for every source.
 *
 * Both sources describe the rotation from the device frame to the world frame ENU (x east,
 * y magnetic north, z up): the W3C orientation sensor's quaternion directly, and the
 * DeviceOrientation angles as R = Rz(alpha) · Rx(beta) · Ry(gamma) (intrinsic Z-X'-Y'').
 */
import { upNorthOfQuaternion } from './quaternion';

const unit = new Float64Array(4);

/**
 * Writes up and north (unit vectors, device frame) for a device→ENU quaternion [x, y, z, w].
 * v_device = Rᵀ · v_world, so up is R's third row and north its second. Returns false (and
 * leaves the outputs alone) for a quaternion that is not finite or far from unit length, which
 * no sensor produces and which would otherwise pass as a rotation with a scale.
 */
export function quaternionUpNorth(outUp: Float64Array, outNorth: Float64Array, qx: number, qy: number, qz: number, qw: number): boolean {
  const n2 = qx * qx + qy * qy + qz * qz + qw * qw;
  if (!(n2 > 0.81 && n2 < 1.21)) return false; // also rejects NaN
  const s = 1 / Math.sqrt(n2);
  unit[0] = qx * s;
  unit[1] = qy * s;
  unit[2] = qz * s;
  unit[3] = qw * s;
  upNorthOfQuaternion(outUp, outNorth, unit);
  return true;
}

const HALF_RAD_PER_DEG = Math.PI / 360;

/**
 * Writes the device→ENU quaternion [x, y, z, w] of DeviceOrientation angles, degrees:
 * q = qz(alpha) ⊗ qx(beta) ⊗ qy(gamma). Returns false when an angle is missing or not finite
 * (Chromium fires one event with nulls on a device without sensors).
 */
export function deviceOrientationQuaternion(out: Float64Array, alphaDeg: number, betaDeg: number, gammaDeg: number): boolean {
  if (!Number.isFinite(alphaDeg) || !Number.isFinite(betaDeg) || !Number.isFinite(gammaDeg)) return false;
  const ca = Math.cos(alphaDeg * HALF_RAD_PER_DEG),
    sa = Math.sin(alphaDeg * HALF_RAD_PER_DEG);
  const cb = Math.cos(betaDeg * HALF_RAD_PER_DEG),
    sb = Math.sin(betaDeg * HALF_RAD_PER_DEG);
  const cg = Math.cos(gammaDeg * HALF_RAD_PER_DEG),
    sg = Math.sin(gammaDeg * HALF_RAD_PER_DEG);
  // qz(a) ⊗ qx(b) = [ca·sb, sa·sb, sa·cb, ca·cb]; then ⊗ qy(g) = [0, sg, 0, cg].
  const x1 = ca * sb,
    y1 = sa * sb,
    z1 = sa * cb,
    w1 = ca * cb;
  out[0] = x1 * cg - z1 * sg;
  out[1] = y1 * cg + w1 * sg;
  out[2] = z1 * cg + x1 * sg;
  out[3] = w1 * cg - y1 * sg;
  return true;
}

/** sin of the smallest angle between the top edge and the vertical for which iOS's heading means something (10°). */
const MIN_TOP_HORIZONTAL = Math.sin((10 * Math.PI) / 180);

/**
 * Magnetic north (unit, horizontal, device frame) from the heading of the device's top edge
 * (iOS's `webkitCompassHeading`: degrees clockwise from magnetic north) and "up" (unit, device
 * frame): the top edge's horizontal part, turned back by the heading about up. Returns false
 * (outputs untouched) when the top edge points within 10° of straight up or down, where it has no
 * heading, or for non-finite input.
 */
export function northOfTopHeading(outNorth: Float64Array, up: ArrayLike<number>, headingOfTopDeg: number): boolean {
  if (!Number.isFinite(headingOfTopDeg)) return false;
  // The top edge is device y; its horizontal part is y − (y·up)·up.
  const k = up[1];
  const hx = -k * up[0],
    hy = 1 - k * up[1],
    hz = -k * up[2];
  const n = Math.hypot(hx, hy, hz);
  if (!(n >= MIN_TOP_HORIZONTAL)) return false;
  const tx = hx / n,
    ty = hy / n,
    tz = hz / n;
  // Heading h is clockwise seen from above, so north is the top edge turned counter-clockwise by h:
  // north = t·cos h + (up × t)·sin h.
  const h = (headingOfTopDeg * Math.PI) / 180,
    c = Math.cos(h),
    sn = Math.sin(h);
  const cx = up[1] * tz - up[2] * ty,
    cy = up[2] * tx - up[0] * tz,
    cz = up[0] * ty - up[1] * tx;
  outNorth[0] = tx * c + cx * sn;
  outNorth[1] = ty * c + cy * sn;
  outNorth[2] = tz * c + cz * sn;
  return true;
}
