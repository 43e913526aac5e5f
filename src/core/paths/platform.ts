/**
 * The default paths: the platform's own attitude (AbsoluteOrientationSensor,
 * deviceorientationabsolute, iOS's compass). With a gyroscope, its up and magnetic north are the
 * measurement the gyroscope-fused attitude corrects itself by, as the field is on the raw path:
 * its heading is judged against the gyroscope (a platform heading that turns while the phone did
 * not is bent), ridden through, realigned; its up corrects the tilt unless the accelerometer
 * does (iOS). Without one, its heading goes through the heading filter alone.
 */
import { DEG_PER_RAD, RAD_PER_DEG, wrap360 } from '../angles';
import { attitudeUpNorth, headingInnovation, headingSdRad, tiltUpdate } from '../attitude';
import { updateAccuracy } from '../accuracy';
import type { FusedSource, PlatformSource } from '../engine-state';
import { updateHeadingFilter, resetHeadingFilter } from '../heading-filter';
import { EVERY_STEP, lowPassGain } from '../low-pass';
import { innovationSigmas, persistentSigma } from '../measurement-noise';
import { deviceOrientationQuaternion, northOfTopHeading, quaternionUpNorth } from '../orientation';
import { judgePlatform, noteInnovationAfter, platformConflictDeg, noteInnovationBefore, resetPlatformJudge } from '../platform-judge';
import { noteTilt, snapshotAttitude } from '../rewind';
import { accuracyInputs } from '../parts/accuracy-inputs';
import { applyHeading, rewindAtOnset, startAttitude, useGyroAttitude } from '../parts/heading-correction';
import type { EngineParts } from '../parts/parts';
import { gyroLate, noiseStepS } from '../parts/reading-clocks';
import { fusedHeading, referenceHeading, tooUncertain, withholdHeading } from '../parts/reference-heading';
import { refreshTrueHeading } from '../parts/true-north';

/**
 * The platform's attitude as the fusion's measurement: its "up" (1σ, rad, persisting for
 * `tiltCorrelationS`), its heading (1σ at least, degrees, persisting for `headingCorrelationS`;
 * iOS's own accuracy, times `accuracyShare`, where it is more), judged against the gyroscope
 * (platform-judge.ts).
 */
export interface PlatformFusionSettings {
  tiltSdRad: number;
  tiltCorrelationS: number;
  headingNoiseDeg: number;
  headingCorrelationS: number;
  accuracyShare: number;
  /**
   * Whether the gyroscope's bias learns from the platform's heading (else only from stillness and
   * tilt). Off: on the 31 tyrex walks it made 12 walks worse by more than 0.3° (a bend believed
   * teaches the bias the bend: Guillaume_iPhone4S_Dist_Texting 15 → 79°) for 10 better
   * (Jakob_iPhone5_Dist_Texting 17 → 5°, the other nine by under 1.5°: Guillaume_iPhone5_NoDist_AR
   * 6.7 → 5.4°), with or without the growth gate
   * (docs/algorithms/platform-judge.md, the do-no-harm rule).
   */
  learnBias: boolean;
  /** How far one platform heading may stray before the gyroscope's judge counts it, 1σ, degrees. */
  gateFloorDeg: number;
  /** Agreement verifies the heading only from this long after the attitude started, s. */
  verifiableAfterS: number;
  /** The time constant of the platform heading's scatter about the gyroscope-carried heading, s. */
  scatterTimeConstantS: number;
}

export const defaultPlatformFusionSettings: Readonly<PlatformFusionSettings> = {
  tiltSdRad: 0.02,
  tiltCorrelationS: 0.5,
  headingNoiseDeg: 2,
  headingCorrelationS: 2,
  accuracyShare: 0.5,
  learnBias: false,
  gateFloorDeg: 8,
  verifiableAfterS: 2,
  scatterTimeConstantS: 10,
};

export interface PlatformPathState {
  readonly settings: Readonly<PlatformFusionSettings>;
  /** The platform heading's recent mean square scatter about the gyroscope-carried heading, deg² (NaN until known). */
  scatterVarDeg2: number;
}

export function createPlatformPath(settings: Partial<PlatformFusionSettings> = {}): PlatformPathState {
  return { settings: { ...defaultPlatformFusionSettings, ...settings }, scatterVarDeg2: NaN };
}

/** A fused attitude from the platform, its up and magnetic north in the scratch vectors. */
export function platformAttitudeHeading(p: EngineParts, tMs: number, source: FusedSource): boolean {
  const st = p.state,
    v = p.scratch;
  p.clocks.orientationTMs = tMs;
  if (waitForLateGyroscope(p, tMs, source)) return false;
  st.tMs = tMs;
  if (useGyroAttitude(p, tMs, source)) return platformFusedHeading(p, tMs, NaN, true);
  if (!referenceHeading(p, p.tilt, tMs, v.northDevice, v.upDevice, source, true, false)) return false;
  // The OS neither tells its fused heading's error nor shows the field, so say nothing
  // rather than guess: no accuracy, and no interference verdict.
  st.fieldUt = 0;
  st.dipDeg = 0;
  st.disturbed = false;
  st.accuracyDeg = null;
  refreshTrueHeading(p);
  return true;
}

/**
 * Whether this platform heading waits for a late gyroscope: the fused attitude is this source's
 * and the gyroscope is late, not gone (parts/reading-clocks.ts); the drawn heading is the
 * gyroscope-carried one meanwhile.
 */
function waitForLateGyroscope(p: EngineParts, tMs: number, source: PlatformSource): boolean {
  return p.settings.gyroFusion && p.state.fused && p.attitude.ready && p.correction.attitudeSource === source && gyroLate(p.clocks, tMs);
}

/**
 * iOS: `webkitCompassHeading` (magnetic, degrees clockwise, of the device's top edge) and
 * `webkitCompassAccuracy` (± degrees; negative means iOS's compass is not calibrated).
 * The screen's top is the top edge turned by the screen angle (frames.ts), so the angle is added.
 */
export function webkitHeading(p: EngineParts, tMs: number, headingOfTopDeg: number, accuracyDeg: number, betaDeg: number, gammaDeg: number): boolean {
  const st = p.state;
  p.clocks.orientationTMs = tMs;
  if (waitForLateGyroscope(p, tMs, 'webkit')) return false;
  st.tMs = tMs;
  if (p.reference.filterSource !== 'webkit') resetHeadingFilter(p.filter);
  p.reference.filterSource = 'webkit';
  st.source = 'webkit';
  if (!(accuracyDeg >= 0)) return withholdHeading(p, 'os-uncalibrated');
  // With the gyroscope (devicemotion's rotationRate) and gravity (its accelerationIncludingGravity),
  // iOS's heading is a measurement of the fused attitude like any platform's.
  if (useGyroAttitude(p, tMs, 'webkit')) return webkitFused(p, tMs, headingOfTopDeg, accuracyDeg, betaDeg, gammaDeg);
  st.axis = 'screen-up';
  st.magneticHeadingDeg = updateHeadingFilter(p.filter, tMs, wrap360(headingOfTopDeg + st.screenAngleDeg));
  st.noHeadingReason = null;
  st.disturbed = false;
  st.accuracyDeg = Math.min(180, accuracyDeg);
  refreshTrueHeading(p);
  return true;
}

function webkitFused(p: EngineParts, tMs: number, headingOfTopDeg: number, accuracyDeg: number, betaDeg: number, gammaDeg: number): boolean {
  const st = p.state,
    v = p.scratch,
    q = v.quat;
  // "Up": from the event's own tilt (beta, gamma: iOS's fused attitude), else from gravity.
  const fromAngles = deviceOrientationQuaternion(q, 0, betaDeg, gammaDeg);
  if (fromAngles) {
    quaternionUpNorth(v.upDevice, v.northDevice, q[0], q[1], q[2], q[3]);
  } else {
    const gr = p.gravity;
    if (!gr.have || tMs - gr.lastTMs > p.clocks.settings.maxGravityAgeMs) return withholdHeading(p, gr.have ? 'stale-accelerometer' : 'no-accelerometer');
    // The attitude's when it has one (the accelerometer corrects it), else gravity's.
    if (p.attitude.ready) attitudeUpNorth(p.attitude, v.upDevice, v.northDevice);
    else {
      const g = gr.g,
        n = Math.hypot(g[0], g[1], g[2]);
      v.upDevice[0] = g[0] / n;
      v.upDevice[1] = g[1] / n;
      v.upDevice[2] = g[2] / n;
    }
  }
  // The top edge pointing (nearly) straight up or down has no heading: the gyroscope carries on.
  if (!northOfTopHeading(v.northDevice, v.upDevice, headingOfTopDeg)) {
    if (p.attitude.ready && st.fused && fusedHeading(p, tMs)) {
      refreshTrueHeading(p);
      return true;
    }
    return withholdHeading(p, 'vertical-axis');
  }
  return platformFusedHeading(p, tMs, accuracyDeg, fromAngles);
}

/**
 * The platform's up and north (scratch vectors) as the fused attitude's measurement.
 * `platformAccuracyDeg`: the platform's own ± (iOS), or NaN; `platformTilt`: its up corrects the tilt.
 */
function platformFusedHeading(p: EngineParts, tMs: number, platformAccuracyDeg: number, platformTilt: boolean): boolean {
  const st = p.state,
    att = p.attitude,
    s = p.platform.settings,
    up = p.scratch.upDevice,
    north = p.scratch.northDevice,
    inn = p.innovation;
  if (!att.ready) {
    if (!startAttitude(p, tMs, up[0], up[1], up[2], north[0], north[1], north[2])) return withholdHeading(p, 'field-parallel-to-gravity');
    resetPlatformJudge(p.platformJudge);
  }
  const dtS = noiseStepS(p.clocks, tMs);
  if (headingInnovation(att, north[0], north[1], north[2], inn)) noteInnovationBefore(p.platformJudge, tMs, inn.innovationRad);
  if (platformTilt) {
    const tiltSigma = persistentSigma(s.tiltSdRad, s.tiltCorrelationS, dtS);
    tiltUpdate(att, tMs, up[0], up[1], up[2], tiltSigma);
    noteTilt(p.rewind, tMs, up[0], up[1], up[2], tiltSigma);
  }
  const noiseDeg = Number.isFinite(platformAccuracyDeg) ? Math.max(s.headingNoiseDeg, s.accuracyShare * platformAccuracyDeg) : s.headingNoiseDeg;
  if (headingInnovation(att, north[0], north[1], north[2], inn)) correctFromPlatform(p, tMs, noiseDeg, dtS);
  snapshotAttitude(p.rewind, att, tMs);
  noteInnovationAfter(p.platformJudge, headingInnovation(att, north[0], north[1], north[2], inn) ? inn.innovationRad : NaN);
  // The platform shows no field: strength and dip are unknown.
  st.fieldUt = 0;
  st.dipDeg = 0;
  // Read before the heading is drawn (which overwrites up and north with the attitude's).
  // A platform heading that disagrees means one of the two is off by about that much (measured
  // on the walks: counting the disagreements the judge leaves out too is what keeps the ± honest
  // on disturbed ones); once a disturbance is declared, the doubt it left is carried instead.
  const innovationDeg = !st.disturbed && headingInnovation(att, north[0], north[1], north[2], inn) ? inn.innovationRad * DEG_PER_RAD : NaN;
  const ok = fusedHeading(p, tMs);
  st.fused = ok;
  if (!ok) return false;
  const a = platformAccuracyInputs(p, tMs, innovationDeg);
  st.accuracyDeg = updateAccuracy(p.accuracy, a);
  if (tooUncertain(p, st.accuracyDeg, a.horizontalShare)) return false;
  refreshTrueHeading(p);
  return true;
}

/** The platform heading judged against the gyroscope-carried one, and taken when believed. */
function correctFromPlatform(p: EngineParts, tMs: number, noiseDeg: number, dtS: number): void {
  const st = p.state,
    att = p.attitude,
    s = p.platform.settings,
    c = p.platformJudge,
    inn = p.innovation,
    north = p.scratch.northDevice;
  const sigmaRad = persistentSigma(noiseDeg * RAD_PER_DEG, s.headingCorrelationS, dtS);
  const gateRad = Math.max(noiseDeg, s.gateFloorDeg) * RAD_PER_DEG;
  judgePlatform(
    c,
    tMs,
    innovationSigmas(inn.innovationRad, inn.predictedVarRad2, gateRad),
    inn.innovationRad,
    tMs - att.readySinceTMs > s.verifiableAfterS * 1000,
  );
  st.disturbed = c.disturbed;
  st.disturbedReason = c.disturbed ? 'heading-innovation' : null;
  // A bend that ramped in was pulling the heading since its growth began: back that far.
  const backS = c.moving ? Math.max(p.correction.settings.rewindS, c.settings.growthWindowS) : p.correction.settings.rewindS;
  if (rewindAtOnset(p, tMs, c.onset, backS)) headingInnovation(att, north[0], north[1], north[2], inn);
  if (!c.use) return;
  noteScatter(p, c.realign, dtS);
  applyHeading(p, tMs, inn, sigmaRad, c.realign, s.learnBias && !c.realign);
}

/** How far the platform's headings stray about the gyroscope-carried one, lately. */
function noteScatter(p: EngineParts, realign: boolean, dtS: number): void {
  const path = p.platform,
    d = p.innovation.innovationRad * DEG_PER_RAD;
  if (realign || !p.correction.confirmed) path.scatterVarDeg2 = NaN;
  else if (!Number.isFinite(path.scatterVarDeg2)) path.scatterVarDeg2 = d * d;
  else path.scatterVarDeg2 += lowPassGain(dtS, path.settings.scatterTimeConstantS, EVERY_STEP) * (d * d - path.scatterVarDeg2);
}

function platformAccuracyInputs(p: EngineParts, tMs: number, innovationDeg: number) {
  const a = accuracyInputs(p, tMs, p.fusedTilt.horizontalShare);
  a.residualUt = 0;
  a.fieldUt = NaN;
  a.horizontalFieldUt = 1;
  a.dipDeg = 0;
  a.localFieldUt = NaN;
  a.localDipDeg = NaN;
  a.modelFieldUt = NaN;
  a.modelDipDeg = NaN;
  a.localFieldSdUt = 0;
  a.localDipSdDeg = 0;
  a.fused = true;
  a.headingSdDeg = headingSdRad(p.attitude) * DEG_PER_RAD;
  a.innovationDeg = innovationDeg;
  a.platformScatterDeg = Number.isFinite(p.platform.scatterVarDeg2) ? Math.sqrt(p.platform.scatterVarDeg2) : 0;
  a.platformConflictDeg = platformConflictDeg(p.platformJudge);
  return a;
}
