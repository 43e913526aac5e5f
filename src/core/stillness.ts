/**
 * Is the phone lying still? Then what the gyroscope reads is its bias, and the fusion can take
 * that as a direct measurement (a zero-rate update, the ZARU of inertial navigation): a phone put
 * down for a few seconds learns a bias that walking would take a minute to show.
 *
 * Still means, over the last second or so: the gyroscope's rates barely vary (their spread, not
 * their size, which is the bias itself), the accelerometer's magnitude barely varies, and the
 * field's direction in the device frame has not turned (a slow turn about the vertical moves the
 * field, not the accelerometer; the field's horizontal part, because under a steep dip the whole
 * field hardly moves when the phone turns about the vertical). Nothing here allocates.
 */
import { RESTART_AFTER_1S, lowPassGain } from './low-pass';

export interface StillnessSettings {
  /** Time constant of the running means and spreads, s. */
  windowS: number;
  /** The gyroscope's rates may spread by this much (1σ, per axis), rad/s. */
  maxGyroSdRadS: number;
  /** The accelerometer's magnitude may spread by this much (1σ), m/s². */
  maxAccelSdMs2: number;
  /** The field's horizontal direction (device frame, low-passed) may turn this far, degrees ... */
  maxFieldTurnDeg: number;
  /** ... and all of that must hold for this long, s. */
  forS: number;
}

export const defaultStillnessSettings: Readonly<StillnessSettings> = {
  windowS: 0.5,
  maxGyroSdRadS: 0.006,
  maxAccelSdMs2: 0.08,
  maxFieldTurnDeg: 0.5,
  forS: 2,
};

export interface StillnessState {
  readonly settings: StillnessSettings;
  readonly gyroMean: Float64Array;
  gyroVar: number;
  lastGyroTMs: number;
  accelMean: number;
  accelVar: number;
  lastAccelTMs: number;
  /** The field's horizontal direction, low-passed, and the direction it has held since `fieldSinceTMs`. */
  readonly fieldLp: Float64Array;
  readonly fieldRef: Float64Array;
  fieldSinceTMs: number;
  lastFieldTMs: number;
  /** Since when every test has passed, ms. */
  stillSinceTMs: number;
}

export function createStillness(settings: Partial<StillnessSettings> = {}): StillnessState {
  return {
    settings: { ...defaultStillnessSettings, ...settings },
    gyroMean: new Float64Array(3),
    gyroVar: Infinity,
    lastGyroTMs: -Infinity,
    accelMean: 0,
    accelVar: Infinity,
    lastAccelTMs: -Infinity,
    fieldLp: new Float64Array(3),
    fieldRef: new Float64Array(3),
    fieldSinceTMs: Infinity,
    lastFieldTMs: -Infinity,
    stillSinceTMs: Infinity,
  };
}

export function resetStillness(s: StillnessState): void {
  s.gyroVar = Infinity;
  s.accelVar = Infinity;
  s.fieldSinceTMs = Infinity;
  s.stillSinceTMs = Infinity;
  s.lastGyroTMs = s.lastAccelTMs = s.lastFieldTMs = -Infinity;
}

function weight(s: StillnessState, dtS: number): number {
  return lowPassGain(dtS, s.settings.windowS, RESTART_AFTER_1S);
}

export function noteGyroForStillness(s: StillnessState, tMs: number, x: number, y: number, z: number): void {
  const k = weight(s, (tMs - s.lastGyroTMs) / 1000);
  const m = s.gyroMean;
  if (k === 1) {
    m[0] = x;
    m[1] = y;
    m[2] = z;
    s.gyroVar = Infinity;
  }
  const dx = x - m[0],
    dy = y - m[1],
    dz = z - m[2];
  m[0] += k * dx;
  m[1] += k * dy;
  m[2] += k * dz;
  const d2 = (dx * dx + dy * dy + dz * dz) / 3;
  s.gyroVar = Number.isFinite(s.gyroVar) ? s.gyroVar + k * (d2 - s.gyroVar) : k < 1 ? d2 : Infinity;
  s.lastGyroTMs = tMs;
}

export function noteAccelForStillness(s: StillnessState, tMs: number, x: number, y: number, z: number): void {
  const n = Math.sqrt(x * x + y * y + z * z);
  const k = weight(s, (tMs - s.lastAccelTMs) / 1000);
  if (k === 1) {
    s.accelMean = n;
    s.accelVar = Infinity;
  }
  const d = n - s.accelMean;
  s.accelMean += k * d;
  s.accelVar = Number.isFinite(s.accelVar) ? s.accelVar + k * (d * d - s.accelVar) : k < 1 ? d * d : Infinity;
  s.lastAccelTMs = tMs;
}

/** A calibrated field reading and the device-frame up it is judged with. */
export function noteFieldForStillness(s: StillnessState, tMs: number, m: Float64Array, up: Float64Array): void {
  // Arrays, not six numbers: numbers passed to a call that is not inlined are heap numbers allocated.
  const mx = m[0],
    my = m[1],
    mz = m[2],
    ux = up[0],
    uy = up[1],
    uz = up[2];
  const un = Math.sqrt(ux * ux + uy * uy + uz * uz);
  if (!(un > 0)) return;
  const d = (mx * ux + my * uy + mz * uz) / (un * un);
  let hx = mx - d * ux,
    hy = my - d * uy,
    hz = mz - d * uz;
  const hn = Math.sqrt(hx * hx + hy * hy + hz * hz);
  if (!(hn > 0)) return;
  hx /= hn;
  hy /= hn;
  hz /= hn;
  const k = weight(s, (tMs - s.lastFieldTMs) / 1000);
  s.lastFieldTMs = tMs;
  const lp = s.fieldLp,
    ref = s.fieldRef;
  if (k === 1) {
    lp[0] = hx;
    lp[1] = hy;
    lp[2] = hz;
  } else {
    lp[0] += k * (hx - lp[0]);
    lp[1] += k * (hy - lp[1]);
    lp[2] += k * (hz - lp[2]);
  }
  const ln = Math.sqrt(lp[0] * lp[0] + lp[1] * lp[1] + lp[2] * lp[2]);
  const cos = (lp[0] * ref[0] + lp[1] * ref[1] + lp[2] * ref[2]) / (ln || 1);
  if (k === 1 || !(cos > Math.cos((s.settings.maxFieldTurnDeg * Math.PI) / 180))) {
    ref[0] = lp[0] / (ln || 1);
    ref[1] = lp[1] / (ln || 1);
    ref[2] = lp[2] / (ln || 1);
    s.fieldSinceTMs = tMs;
  }
}

/** Whether the phone is still at tMs (all three tests, for `forS`). */
export function isStill(s: StillnessState, tMs: number): boolean {
  const st = s.settings;
  const fresh = tMs - s.lastGyroTMs < 250 && tMs - s.lastAccelTMs < 250 && tMs - s.lastFieldTMs < 500;
  const quiet = fresh && s.gyroVar < st.maxGyroSdRadS ** 2 && s.accelVar < st.maxAccelSdMs2 ** 2 && tMs - s.fieldSinceTMs >= st.forS * 1000;
  if (!quiet) {
    s.stillSinceTMs = Infinity;
    return false;
  }
  if (s.stillSinceTMs === Infinity) s.stillSinceTMs = tMs;
  return tMs - s.stillSinceTMs >= st.forS * 1000;
}
