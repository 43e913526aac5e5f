/**
 * Frames and reference directions.
 *
 * Device frame (W3C Generic Sensor "device coordinate system", same as Android):
 * x to the right of the screen, y towards its top, z out of the screen, in the device's
 * natural (portrait) orientation. Readings arrive in this frame; the screen rotation is
 * not applied to them but given separately as `screen.orientation.angle`.
 *
 * World frame: ENU (x east, y north, z up).
 *
 * Screen rotation: `screen.orientation.angle` a is how far the device is turned counter-
 * clockwise from its natural orientation (Android's Display rotation; Blink's web tests fake
 * "turned 90° to the right" as 270). So the screen's top as the user sees it is the device
 * vector (sin a, cos a, 0): at 90° the device's right edge, at 180° its bottom edge, at 270° its
 * left edge. Chromium's quaternion remap (reading · Rz(−a)) agrees. Chromium's own xyz remap for
 * `referenceFrame: 'screen'` had the opposite sign until 2026, which is one reason the app reads
 * every sensor in the device frame and applies the angle itself, here.
 */

/** The reference direction whose heading is shown (trace-format.md, "Truth"). */
export type Axis = 'screen-up' | 'camera';
/** What the user asks for: one of the axes, or `auto` (flat → screen-up, upright → camera). */
export type AxisMode = Axis | 'auto';

export type ScreenAngleDeg = 0 | 90 | 180 | 270;

/** Accepts only the four angles that `screen.orientation.angle` can take. */
export function isScreenAngle(v: unknown): v is ScreenAngleDeg {
  return v === 0 || v === 90 || v === 180 || v === 270;
}

/** sin of a screen angle, exact (no rounding residue at 90°, 180°, 270°); no allocation. */
function screenSin(angleDeg: ScreenAngleDeg): number {
  return angleDeg === 90 ? 1 : angleDeg === 270 ? -1 : 0;
}
function screenCos(angleDeg: ScreenAngleDeg): number {
  return angleDeg === 0 ? 1 : angleDeg === 180 ? -1 : 0;
}

/**
 * Writes the pointing frame of a reference direction, in device coordinates, as three unit
 * vectors: forward (the reference direction), right, and down (forward × right = down, so the
 * triple is a right-handed NED-style body frame, which is what AN4248 assumes).
 *
 * - `screen-up`: forward = the screen's top, down = into the screen (−z).
 * - `camera`: forward = where the back camera looks (−z), down = the screen's bottom.
 *
 * @param out 9 numbers: forward xyz, right xyz, down xyz (device frame)
 */
export function pointingFrame(out: Float64Array, axis: Axis, screenAngleDeg: ScreenAngleDeg): Float64Array {
  const s = screenSin(screenAngleDeg),
    c = screenCos(screenAngleDeg);
  // screen-up and screen-right in device coordinates
  const upX = s,
    upY = c;
  const rightX = c,
    rightY = -s;
  if (axis === 'screen-up') {
    out[0] = upX;
    out[1] = upY;
    out[2] = 0;
    out[3] = rightX;
    out[4] = rightY;
    out[5] = 0;
    out[6] = 0;
    out[7] = 0;
    out[8] = -1;
  } else {
    out[0] = 0;
    out[1] = 0;
    out[2] = -1;
    out[3] = rightX;
    out[4] = rightY;
    out[5] = 0;
    out[6] = -upX;
    out[7] = -upY;
    out[8] = 0;
  }
  return out;
}
