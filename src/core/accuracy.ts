/**
 * The stated accuracy (± degrees, like iOS's headingAccuracy): a figure the true error should
 * stay within at least two times in three, and not padded beyond twice what it has to cover.
 *
 * It is the root-sum-square of what is known to bend the heading, divided by the reference
 * direction's horizontal share (a direction near vertical has a poorly defined heading):
 * - the calibration's residual as a hard-iron error across the horizontal field, asin(e/H);
 * - a field that is not the local one (strength or dip): bent by something near, partly in
 *   direction too; with a share of the model's mismatch, since the local field is itself learned;
 * - with a gyroscope: the filter's own heading uncertainty (which grows while it rides through a
 *   disturbance, at the pace its bias uncertainty allows), and never less than a share of a
 *   disagreement between the field and the gyroscope (one of them is off by about that much);
 * - without one: the tilt error that shaking puts into the heading through the dip, the scatter the
 *   heading filter measured, and while the heading is held or follows a distrusted field, growth;
 *   that doubt fades afterwards rather than vanishing, because the field just after a
 *   disturbance is often still bent below the gates;
 * - a floor.
 */
import { DEG_PER_RAD, RAD_PER_DEG } from './angles';

export interface AccuracySettings {
  /** Multiples of the filter's heading 1σ counted. */
  headingSdShare: number;
  /** Shares of the field-mismatch terms: now against the local field, and against the model. */
  mismatchShare: number;
  modelMismatchShare: number;
  /**
   * Without a gyroscope, the share of the mismatch against the local field, counted only beyond
   * this many of the local field's own standard deviations (a clean walk's field scatters about it
   * by that much, a bend below the gates goes further): nothing else sees a bend the heading follows.
   */
  mismatchShareWithoutGyro: number;
  mismatchFreeSigmasWithoutGyro: number;
  /** Share of how the local field scatters (place to place, orientation to orientation), as a bend. */
  scatterShare: number;
  /** Without a gyroscope: shares of the tilt from |a| shaking, of the accelerometer's direction scatter, and of the filter's scatter. */
  shakeShare: number;
  tiltScatterShare: number;
  noiseShare: number;
  /** The floor, with a gyroscope and without: what nothing here sees (the building's own bend of the field). */
  floorDeg: number;
  floorWithoutGyroDeg: number;
  /** Without a gyroscope: added while the field is distrusted, then growth while the heading is held, °/s. */
  disturbedDeg: number;
  heldGrowthDegS: number;
  /** Without a gyroscope, following a bent field: at least this share of the bend it may have. */
  bendShare: number;
  /** With a gyroscope: never below this share of the field-gyroscope disagreement. */
  innovationShare: number;
  /**
   * On the default paths (the platform's heading is the measurement): shares of how the platform's
   * heading scatters about the gyroscope-carried one (its recent RMS), and the floor: the
   * platform's own error, which nothing here sees, is at least this.
   */
  platformScatterShare: number;
  platformFloorDeg: number;
  /**
   * On the default paths, where the platform stands steady at one level and the heading drawn at
   * another (a bend ridden through, or a take not yet proven): at least this share of the gap
   * between them, so that the ± says one of the two is that far off; past the heading's
   * withholding point (90°) the heading is withheld. 0.75: of the shares that keep every tyrex
   * walk within the do-no-harm rule (0.5-0.9), the one (with 0.7) that makes the most walks' ±
   * honest, 17 of 31. 1, covering both levels whole, withholds headings past 90° that were right
   * (Jakob_iPhone4S_Dist_AR's p95 error +1.1°); 1 with the term capped at 90° (never withheld for
   * it) passes but leaves the ± wider than twice the p68 error on 3 walks more
   * (docs/algorithms/platform-judge.md).
   */
  platformConflictShare: number;
  /** The doubt a disturbance leaves fades with this time constant, s. */
  afterDisturbanceS: number;
}

/**
 * Chosen on the tyrex walks by cross-validation over people (docs/algorithms/accuracy.md, docs/evaluation.md): the
 * shares that give the most walks a coverage of at least 68% without a median wider than twice
 * the error it must cover (the two without-gyroscope mismatch settings at both rates, issue #23:
 * bench/cross-validate-accuracy-no-gyro-grid.json).
 */
export const defaultAccuracySettings: Readonly<AccuracySettings> = {
  headingSdShare: 1.5,
  mismatchShare: 0.5,
  modelMismatchShare: 0.1,
  mismatchShareWithoutGyro: 1.2,
  mismatchFreeSigmasWithoutGyro: 1.5,
  scatterShare: 0.5,
  shakeShare: 0.6,
  tiltScatterShare: 0.5,
  noiseShare: 1.5,
  floorDeg: 2,
  floorWithoutGyroDeg: 1,
  disturbedDeg: 3,
  heldGrowthDegS: 10,
  bendShare: 1,
  innovationShare: 0.5,
  platformScatterShare: 1.5,
  platformFloorDeg: 2,
  platformConflictShare: 0.75,
  afterDisturbanceS: 5,
};

/** What the accuracy is judged from, one object reused by the engine. */
export interface AccuracyInputs {
  tMs: number;
  /** The calibration's residual as a field error, µT. */
  residualUt: number;
  /** |B|, its horizontal part and dip, as measured, µT and degrees. */
  fieldUt: number;
  horizontalFieldUt: number;
  dipDeg: number;
  /** The local field learned (NaN until known) and the model's (NaN without a position). */
  localFieldUt: number;
  localDipDeg: number;
  modelFieldUt: number;
  modelDipDeg: number;
  /** Horizontal share of the reference direction, 0..1. */
  horizontalShare: number;
  fused: boolean;
  /** With a gyroscope: the filter's heading 1σ and the field's disagreement with it, degrees. */
  headingSdDeg: number;
  innovationDeg: number;
  /** Without a gyroscope: tilt from shaking (rad), the accelerometer direction's scatter (rad), and the filter's measured scatter (degrees). */
  shakeTiltRad: number;
  directionScatterRad: number;
  filterNoiseDeg: number;
  /** How clean readings scatter about the local field: strength (µT) and dip (degrees), 1σ. */
  localFieldSdUt: number;
  localDipSdDeg: number;
  /** Following a field known to be bent (no gyroscope, after the hold): at least this far off, degrees; else 0. */
  bendDeg: number;
  disturbed: boolean;
  /** Without a gyroscope: how long the heading has been held against a distrusted field, s (0 when not). */
  heldS: number;
  /** On the default paths: the platform heading's recent RMS scatter about the gyroscope-carried heading, degrees; NaN on the raw path. */
  platformScatterDeg: number;
  /** On the default paths: how far apart the platform's level and the drawn heading's stand (platform-judge.ts), degrees; 0 without a conflict, NaN on the raw path. */
  platformConflictDeg: number;
}

export function createAccuracyInputs(): AccuracyInputs {
  return {
    tMs: 0,
    residualUt: 0,
    fieldUt: 0,
    horizontalFieldUt: 0,
    dipDeg: 0,
    localFieldUt: NaN,
    localDipDeg: NaN,
    modelFieldUt: NaN,
    modelDipDeg: NaN,
    horizontalShare: 1,
    fused: false,
    headingSdDeg: 0,
    innovationDeg: 0,
    shakeTiltRad: 0,
    directionScatterRad: 0,
    filterNoiseDeg: 0,
    localFieldSdUt: 0,
    localDipSdDeg: 0,
    bendDeg: 0,
    disturbed: false,
    heldS: 0,
    platformScatterDeg: NaN,
    platformConflictDeg: NaN,
  };
}

export interface AccuracyState {
  readonly settings: AccuracySettings;
  /** Doubt carried from a disturbance, degrees, fading once the field is clean. */
  carriedDeg: number;
  carriedTMs: number;
  /** The field terms (deg²) and the stated accuracy (degrees) of the last reading whose field was used. */
  lastUsedField2: number;
  lastUsedAccDeg: number;
}

export function createAccuracy(settings: Partial<AccuracySettings> = {}): AccuracyState {
  return { settings: { ...defaultAccuracySettings, ...settings }, carriedDeg: 0, carriedTMs: 0, lastUsedField2: 0, lastUsedAccDeg: 0 };
}

/** Forgets a disturbance's doubt (the calibration changed: it was measured through the old one). */
export function dropCarriedDoubt(s: AccuracyState): void {
  s.carriedDeg = 0;
  s.lastUsedAccDeg = 0;
}

/** The heading error (degrees) a field error of e µT can make in a horizontal field of h µT. */
export function asinDeg(eUt: number, hUt: number): number {
  return Math.asin(Math.min(1, Math.max(0, eUt) / hUt)) * DEG_PER_RAD;
}

/** A bend of Δdip in the vertical plane, if it were across the horizontal, turns the heading by Δdip·B/H. */
function dipBendDeg(dipDeg: number, refDipDeg: number, atDipDeg = dipDeg): number {
  return Math.abs(dipDeg - refDipDeg) / Math.max(0.2, Math.cos(atDipDeg * RAD_PER_DEG));
}

/** The stated accuracy now, degrees in (0, 180]. */
export function updateAccuracy(s: AccuracyState, x: AccuracyInputs): number {
  const a = s.settings;
  const h = Math.max(x.horizontalFieldUt, 1e-3);
  const calDeg = asinDeg(x.residualUt, h);
  let field2 = 0;
  const share = x.fused ? a.mismatchShare : a.mismatchShareWithoutGyro,
    free = x.fused ? 0 : a.mismatchFreeSigmasWithoutGyro;
  const freeUt = free > 0 && x.localFieldSdUt > 0 ? free * x.localFieldSdUt : 0,
    freeDipDeg = free > 0 && x.localDipSdDeg > 0 ? free * x.localDipSdDeg : 0;
  if (Number.isFinite(x.localFieldUt)) field2 += (share * asinDeg(Math.abs(x.fieldUt - x.localFieldUt) - freeUt, h)) ** 2;
  if (Number.isFinite(x.localDipDeg)) field2 += (share * dipBendDeg(Math.max(0, Math.abs(x.dipDeg - x.localDipDeg) - freeDipDeg), 0, x.dipDeg)) ** 2;
  if (Number.isFinite(x.modelFieldUt)) field2 += (a.modelMismatchShare * asinDeg(Math.abs(x.fieldUt - x.modelFieldUt), h)) ** 2;
  if (Number.isFinite(x.modelDipDeg)) field2 += (a.modelMismatchShare * dipBendDeg(x.dipDeg, x.modelDipDeg)) ** 2;
  field2 += (a.scatterShare * asinDeg(x.localFieldSdUt, h)) ** 2 + ((a.scatterShare * x.localDipSdDeg) / Math.max(0.2, Math.cos(x.dipDeg * RAD_PER_DEG))) ** 2;
  // With a gyroscope a field known to be bent is not used at all: the heading carries what the
  // field was bent by when it was last used, not what it is bent by now.
  if (x.fused && x.disturbed) field2 = s.lastUsedField2;
  else s.lastUsedField2 = field2;
  let own2: number;
  if (x.fused) {
    own2 = (a.headingSdShare * x.headingSdDeg) ** 2;
    if (Number.isFinite(x.platformScatterDeg)) own2 += (a.platformScatterShare * x.platformScatterDeg) ** 2;
  } else {
    // A tilt error becomes a heading error through the dip (×tan(dip)).
    const tanDip = Math.tan(Math.min(80, Math.abs(x.dipDeg)) * RAD_PER_DEG);
    const shakeDeg = a.shakeShare * x.shakeTiltRad * tanDip * DEG_PER_RAD;
    const scatterDeg = a.tiltScatterShare * x.directionScatterRad * tanDip * DEG_PER_RAD;
    own2 = shakeDeg ** 2 + scatterDeg ** 2 + (a.noiseShare * x.filterNoiseDeg) ** 2;
  }
  const floorDeg = Number.isFinite(x.platformScatterDeg) ? a.platformFloorDeg : x.fused ? a.floorDeg : a.floorWithoutGyroDeg;
  let acc = Math.sqrt(calDeg ** 2 + field2 + own2 + floorDeg ** 2) / Math.max(x.horizontalShare, 0.1);
  const dtS = Math.max(0, (x.tMs - s.carriedTMs) / 1000);
  s.carriedTMs = x.tMs;
  if (x.fused) {
    // The filter's uncertainty grew while it rode through and shrinks as the field comes back:
    // it is the doubt, nothing is carried beside it.
    s.carriedDeg = 0;
  } else if (x.disturbed) {
    // Held, or following a field that lies: the longer, the less sure, and never less than the bend.
    acc = Math.max(acc + a.disturbedDeg + a.heldGrowthDegS * x.heldS, a.bendShare * x.bendDeg);
    s.carriedDeg = Math.min(180, acc);
  } else {
    s.carriedDeg *= Math.exp(-dtS / a.afterDisturbanceS);
    acc = Math.max(acc, s.carriedDeg);
  }
  if (x.fused && Number.isFinite(x.innovationDeg)) acc = Math.max(acc, a.innovationShare * Math.abs(x.innovationDeg));
  // Covering the other level means reaching it, and its own error beyond.
  if (x.fused && x.platformConflictDeg > 0) acc = Math.max(acc, a.platformConflictShare * x.platformConflictDeg + floorDeg);
  // Riding through on the gyroscope, the heading is no better than it was when the field was last used.
  if (x.fused && x.disturbed) acc = Math.max(acc, s.lastUsedAccDeg);
  else if (x.fused) s.lastUsedAccDeg = acc;
  return Math.min(180, Math.max(acc, floorDeg));
}
