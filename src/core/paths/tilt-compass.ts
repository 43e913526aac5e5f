/**
 * The magnetometer without a gyroscope: the tilt compass (tilt.ts, against gravity's pose
 * estimate) through the heading filter. A distrusted field holds a heading a clean field gave
 * for a few seconds at most, then is followed, flagged, unless it is bent too far to follow.
 */
import { DEG_PER_RAD, RAD_PER_DEG } from '../angles';
import { updateAccuracy } from '../accuracy';
import { directionScatterRad, gravitySettling, shakeTiltRad } from '../gravity';
import { judgeInterference } from '../interference';
import { accuracyInputs } from '../parts/accuracy-inputs';
import { bendDeg, fieldReading, noteLocalField } from '../parts/local-field';
import type { EngineParts } from '../parts/parts';
import { referenceHeading, withholdHeading } from '../parts/reference-heading';

export interface TiltCompassSettings {
  /** A distrusted field holds the heading for at most this long; then it is followed, flagged, s. */
  maxHoldS: number;
  /** ... unless it is bent further than this from the local field (as a heading error): then there is no heading, degrees. */
  maxFollowBendDeg: number;
  /**
   * The most per-reading noise a still phone's magnetometer has, across the horizontal field, µT:
   * a heading that scatters more than this makes of the horizontal field (an arm swinging while
   * running; a walker's sway seen at 10 Hz) is moving, and the heading filter's mean at rest is
   * kept short (heading-filter.ts, `movingTimeConstantS`). Infinity: never.
   */
  stillNoiseUt: number;
}

export const defaultTiltCompassSettings: Readonly<TiltCompassSettings> = {
  maxHoldS: 3,
  maxFollowBendDeg: 60,
  stillNoiseUt: 1.5,
};

export interface TiltCompassState {
  readonly settings: Readonly<TiltCompassSettings>;
  /** A clean field has been seen since the stream started. */
  cleanFieldSeen: boolean;
}

export function createTiltCompassPath(settings: Partial<TiltCompassSettings> = {}): TiltCompassState {
  return { settings: { ...defaultTiltCompassSettings, ...settings }, cleanFieldSeen: false };
}

/** One calibrated field reading `m` (µT, device frame) through the tilt compass; whether it gives a heading. */
export function tiltCompassHeading(p: EngineParts, tMs: number, m: Float64Array): boolean {
  const st = p.state,
    t = p.tiltCompass,
    s = t.settings;
  const settling = judgeTiltedField(p, tMs, m);
  // Hold only a heading a clean field gave, and only for a few seconds: a needle that never
  // moves again, however the phone is turned, is worse than one that follows a bent field,
  // flagged. A field bent too far to follow, or one that has never been clean, gives no heading.
  const heldS = (tMs - p.interference.sinceTMs) / 1000;
  const hold = st.disturbed && p.correction.confirmed && st.magneticHeadingDeg !== null && heldS <= s.maxHoldS;
  if (st.disturbed && !hold) {
    if (!t.cleanFieldSeen) return withholdHeading(p, 'disturbed-field');
    if (bendDeg(p) > s.maxFollowBendDeg) return withholdHeading(p, 'disturbed-field');
  }
  if (!hold) {
    if (!referenceHeading(p, p.tilt, tMs, m, p.gravity.pose, 'magnetometer', true, settling, stillNoiseDeg(p, s.stillNoiseUt))) return false;
    p.correction.confirmed = !st.disturbed;
    if (!st.disturbed) t.cleanFieldSeen = true;
  }
  const a = accuracyInputs(p, tMs, p.tilt.horizontalShare);
  a.fused = false;
  a.shakeTiltRad = shakeTiltRad(p.gravity);
  a.directionScatterRad = directionScatterRad(p.gravity);
  a.filterNoiseDeg = Math.sqrt(p.reference.scatterVarDeg2);
  a.heldS = hold ? heldS : 0;
  a.bendDeg = st.disturbed && !hold ? bendDeg(p) : 0;
  st.accuracyDeg = updateAccuracy(p.accuracy, a);
  return true;
}

/** What `noiseUt` across the horizontal field (the local one's, else this reading's) turns the heading by, degrees. */
function stillNoiseDeg(p: EngineParts, noiseUt: number): number {
  if (!Number.isFinite(noiseUt)) return Infinity;
  const st = p.state,
    it = p.interference;
  const known = Number.isFinite(it.localFieldUt) && it.localDipKnown;
  const horizontalUt = (known ? it.localFieldUt : st.fieldUt) * Math.cos((known ? it.localDipDeg : st.dipDeg) * RAD_PER_DEG);
  return horizontalUt > noiseUt ? Math.asin(noiseUt / horizontalUt) * DEG_PER_RAD : Infinity;
}

/**
 * The field's strength and dip against gravity, judged; returns whether gravity is still
 * settling on a new pose (then the dip is the lag's as much as the field's: a pose the phone has
 * left must not judge the field).
 */
function judgeTiltedField(p: EngineParts, tMs: number, m: Float64Array): boolean {
  const st = p.state,
    gr = p.gravity,
    lf = p.localField,
    it = p.interference;
  p.tiltFn(p.tilt, m, gr.pose, st.axis, st.screenAngleDeg, p.tiltSettings);
  st.fieldUt = p.tilt.fieldUt;
  st.dipDeg = p.tilt.dipDeg;
  const shakeDeg = shakeTiltRad(gr) * DEG_PER_RAD;
  const settling = gravitySettling(gr, tMs);
  const lagDeg = settling ? Math.max(gr.lagRad * DEG_PER_RAD, lf.minSettlingLagDeg) : 0;
  const r = fieldReading(p, tMs, lf.dipSlackSigmas * shakeDeg + lf.dipSlackPerLag * lagDeg, !settling && shakeDeg < lf.trustedTiltRad * DEG_PER_RAD);
  r.gyro = false;
  r.innovationSigmas = NaN;
  r.innovationDeg = NaN;
  r.headingSdDeg = NaN;
  r.verifiable = false;
  st.disturbed = judgeInterference(it, r);
  st.disturbedReason = it.reason;
  noteLocalField(p);
  return settling;
}
