/**
 * The magnetometer with a gyroscope: the calibrated field is a heading measurement of the
 * gyroscope-fused attitude (attitude.ts). Its strength and dip are measured against the
 * attitude's up, which walking does not shake as it shakes the accelerometer; the interference
 * judge decides whether the field is used; a disturbance noticed late is rewound out.
 */
import { DEG_PER_RAD, RAD_PER_DEG } from '../angles';
import { attitudeUpNorth, headingInnovation, headingSdRad, tiltSdRad } from '../attitude';
import { updateAccuracy } from '../accuracy';
import { forgetHeadingVerification, judgeInterference } from '../interference';
import { gateWidthRad, headingSigmaRad, innovationSigmas, whiteHeadingNoiseRad } from '../measurement-noise';
import { snapshotAttitude } from '../rewind';
import { noteFieldForStillness } from '../stillness';
import { accuracyInputs } from '../parts/accuracy-inputs';
import { applyHeading, rewindAtOnset, startAttitude } from '../parts/heading-correction';
import { fieldReading, noteLocalField } from '../parts/local-field';
import type { EngineParts } from '../parts/parts';
import { noiseStepS } from '../parts/reading-clocks';
import { fusedHeading, tooUncertain, withholdHeading } from '../parts/reference-heading';

export interface FieldFusionSettings {
  /** The magnetometer's own (white) noise, µT, across the horizontal field. */
  magnetometerNoiseUt: number;
  /** A floor for what the model of the field leaves out (a calibration residual, the building's own field), 1σ, degrees ... */
  headingNoiseFloorDeg: number;
  /** ... which persists for about this long, s. */
  headingNoiseCorrelationS: number;
  /** How far one field reading's heading may stray beyond its white noise before the innovation gate counts it, 1σ, degrees. */
  innovationGateFloorDeg: number;
  /** A fresh attitude's tilt is still settling for this long: agreement then verifies nothing, ms. */
  verifiableAfterMs: number;
  /** The fused attitude starts only when the accelerometer is within this of the pose estimate, rad (20°). */
  startLagRad: number;
}

export const defaultFieldFusionSettings: Readonly<FieldFusionSettings> = {
  magnetometerNoiseUt: 1,
  headingNoiseFloorDeg: 2,
  headingNoiseCorrelationS: 2,
  innovationGateFloorDeg: 8,
  verifiableAfterMs: 10_000,
  startLagRad: 20 * RAD_PER_DEG,
};

/**
 * Whether the fused attitude may take this field: it runs already, or gravity has nearly caught
 * up with the pose (right after a tumble it is tens of degrees behind, and a wrong tilt takes the
 * filter many seconds to unlearn; until then the tilt compass answers).
 */
export function fieldFusionReady(p: EngineParts): boolean {
  return p.attitude.ready || p.gravity.lagRad < p.fieldFusion.startLagRad;
}

/** One calibrated field reading `m` (µT, device frame) through the fusion; whether it gives a heading to draw. */
export function fieldFusedHeading(p: EngineParts, tMs: number, m: Float64Array): boolean {
  const att = p.attitude,
    f = p.fieldFusion,
    inn = p.innovation,
    it = p.interference;
  if (!att.ready && !startFromField(p, tMs, m)) return withholdHeading(p, 'field-parallel-to-gravity');
  measureField(p, tMs, m);
  const have = headingInnovation(att, m[0], m[1], m[2], inn);
  // The field's heading noise: its own (white) noise across the horizontal field, and the floor
  // for what the model leaves out, which persists over many readings and so counts as fewer of them.
  const whiteRad = whiteHeadingNoiseRad(f.magnetometerNoiseUt, p.tilt.horizontalFieldUt);
  const sigmaRad = headingSigmaRad(whiteRad, f.headingNoiseFloorDeg, f.headingNoiseCorrelationS, noiseStepS(p.clocks, tMs));
  judgeField(p, tMs, have, whiteRad);
  rewindAtOnset(p, tMs, it.onset);
  // The bias learns only from a heading a clean field has confirmed (before that, corrections
  // are the heading being put right, not the gyroscope drifting), and from a field that sits
  // close to the local one (one creeping away turns the heading as a drift would).
  if (it.use && have) applyHeading(p, tMs, inn, sigmaRad, it.realign, it.verified && it.steady);
  snapshotAttitude(p.rewind, att, tMs);
  return drawFusedHeading(p, tMs, m);
}

/** Up from the estimate that follows a new pose (the plain one lags seconds behind a tumble), north from the field. */
function startFromField(p: EngineParts, tMs: number, m: Float64Array): boolean {
  const g = p.gravity.pose;
  if (!startAttitude(p, tMs, g[0], g[1], g[2], m[0], m[1], m[2])) return false;
  forgetHeadingVerification(p.interference);
  return true;
}

/** Strength, dip and the horizontal field, measured against the fused attitude's up. */
function measureField(p: EngineParts, tMs: number, m: Float64Array): void {
  const st = p.state,
    up = p.scratch.upDevice;
  attitudeUpNorth(p.attitude, up, p.scratch.northDevice);
  noteFieldForStillness(p.stillness, tMs, m, up);
  p.tiltFn(p.tilt, m, up, st.axis, st.screenAngleDeg, p.tiltSettings);
  st.fieldUt = p.tilt.fieldUt;
  st.dipDeg = p.tilt.dipDeg;
}

/** The interference judge's verdict on this field, into the state. */
function judgeField(p: EngineParts, tMs: number, have: boolean, whiteRad: number): void {
  const st = p.state,
    att = p.attitude,
    inn = p.innovation,
    it = p.interference,
    lf = p.localField;
  const tiltSdDeg = tiltSdRad(att) * DEG_PER_RAD;
  const r = fieldReading(p, tMs, lf.dipSlackSigmas * tiltSdDeg, tiltSdRad(att) < lf.trustedTiltRad);
  r.gyro = true;
  // The gate judges one reading against how far one reading strays (not against the stretched
  // noise the gain uses for errors that persist): a bend that comes and goes is what it must catch.
  const gateRad = gateWidthRad(whiteRad, p.fieldFusion.innovationGateFloorDeg);
  r.innovationSigmas = have ? innovationSigmas(inn.innovationRad, inn.predictedVarRad2, gateRad) : NaN;
  r.innovationDeg = have ? inn.innovationRad * DEG_PER_RAD : NaN;
  r.headingSdDeg = headingSdRad(att) * DEG_PER_RAD;
  // A fresh attitude's tilt is still settling: agreement then proves nothing.
  r.verifiable = tMs - att.readySinceTMs > p.fieldFusion.verifiableAfterMs;
  st.disturbed = judgeInterference(it, r);
  st.disturbedReason = it.reason;
  noteLocalField(p);
}

/** The attitude's heading, its stated accuracy, and whether it is believed enough to draw. */
function drawFusedHeading(p: EngineParts, tMs: number, m: Float64Array): boolean {
  const st = p.state,
    att = p.attitude,
    inn = p.innovation;
  const ok = fusedHeading(p, tMs);
  st.fused = ok;
  if (!ok) return false;
  // A heading no clean field has ever set is no heading: the attitude runs on, the needle waits.
  if (!p.correction.confirmed) return withholdHeading(p, 'disturbed-field');
  const a = accuracyInputs(p, tMs, p.fusedTilt.horizontalShare);
  a.fused = true;
  a.headingSdDeg = headingSdRad(att) * DEG_PER_RAD;
  // Field and gyroscope disagreeing by x means one of them is off by about that much (unless the
  // field is known to be bent, when the gyroscope is the one believed); read after the update.
  a.innovationDeg = !st.disturbed && headingInnovation(att, m[0], m[1], m[2], inn) ? inn.innovationRad * DEG_PER_RAD : NaN;
  st.accuracyDeg = updateAccuracy(p.accuracy, a);
  return !tooUncertain(p, st.accuracyDeg, a.horizontalShare);
}
