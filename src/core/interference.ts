/**
 * Magnetic interference: is the field the magnetometer measures the Earth's, here? A disturbance
 * is a change, so the judge learns the steady field of the place the phone is in (its strength
 * and dip, through the calibration in use) and gates on departures from that, on sudden changes,
 * and (with a gyroscope) on a heading the gyroscope did not turn to. The World Magnetic Model is
 * only a wide bound on what a local field can be: indoors 10-20 % off the model is normal (the
 * tyrex room reads 36-43 µT and 53-59° against the model's 47 µT and 61°), and gating on the
 * model there flagged clean walks most of the time and admitted readings only at the headings
 * whose residual error had one sign.
 *
 * A disturbance starts at once (and says so: `onset`, for the engine to take the field's last
 * seconds out of the heading) and ends after the field has been clean for a while. Ways out, so
 * that nothing holds for ever:
 * - a field that sits steady away from the learned one, inside the model's bound, and (with a
 *   gyroscope) turning the way the gyroscope says, is the new normal: the phone moved somewhere else;
 * - a clean-looking field that keeps disagreeing with the heading wins after a wait: the heading,
 *   not the field, was wrong (it started inside a disturbance); a heading that a clean field has
 *   confirmed waits much longer, so a lasting disturbance cannot take over a good heading.
 */
import { CLAMP_TO_1S, type StepRule, lowPassGain } from './low-pass';

/** The short average follows readings up to 5 s apart; after a longer gap (or none) it is seeded afresh, not averaged. */
const AVERAGE_STEP: StepRule = { maxStepS: 5, maxIncluded: true, gapGain: 0, noStepGain: 0 };

export interface InterferenceSettings {
  /** |B| may differ from the local field's strength by this share. */
  fieldShare: number;
  /** The dip may differ from the local field's by this much (plus what the tilt's uncertainty adds), degrees. */
  dipDeg: number;
  /** |B| this far from its own average over the last second is a magnet going by, not a turn, µT. */
  jumpUt: number;
  /** Time constant of that short average, s. */
  averageTimeConstantS: number;
  /** The local field is learned with this time constant, s ... */
  referenceTimeConstantS: number;
  /** ... and is known after about this long (after it was seeded, or relearned); until then the gates are up to twice as wide, s. */
  referenceSettleS: number;
  /** A local field at all: within this share of the model's strength (or 22-67 µT without a position) ... */
  sanityFieldShare: number;
  /** ... and this many degrees of its inclination. */
  sanityDipDeg: number;
  /** A field steady away from the local one for this long (inside the sanity bound) is the new normal, s ... */
  newNormalAfterS: number;
  /** ... with a gyroscope, only if no reading meanwhile disagreed with the heading by more than this many σ. */
  newNormalInnovationSigmas: number;
  /** With a gyroscope: an innovation beyond this many σ of what the filter expects is a field that moved. */
  innovationSigmas: number;
  /**
   * ... unless it has disagreed, with a field that otherwise looks clean, for this long: then the
   * heading was what was wrong, s. A heading a clean field has confirmed (`verifyAfterS` of close
   * agreement) waits `realignVerifiedAfterS` instead.
   */
  realignAfterS: number;
  realignVerifiedAfterS: number;
  verifyAfterS: number;
  /** ... agreement meaning an innovation within this many σ. */
  verifySigmas: number;
  /** A verified heading whose uncertainty has grown past this (a long ride-through) is verified no more, degrees. */
  unverifyHeadingSdDeg: number;
  /** Clean for this long before the field is trusted again, s. */
  clearAfterS: number;
}

/**
 * One set with a gyroscope, one without. Without a gyroscope a false alarm freezes the needle
 * while a missed one only lets the field through, so the gates are wider, the dip (measured
 * against a shaken accelerometer) counts for less, and there is no innovation.
 */
export const defaultInterferenceSettings: Readonly<InterferenceSettings> = {
  fieldShare: 0.35,
  dipDeg: 9,
  jumpUt: 6,
  averageTimeConstantS: 1,
  referenceTimeConstantS: 60,
  referenceSettleS: 5,
  sanityFieldShare: 0.35,
  sanityDipDeg: 20,
  newNormalAfterS: 5,
  newNormalInnovationSigmas: 2,
  innovationSigmas: 3,
  realignAfterS: 3,
  realignVerifiedAfterS: 30,
  verifyAfterS: 5,
  verifySigmas: 1,
  unverifyHeadingSdDeg: 5,
  clearAfterS: 1,
};
export const defaultInterferenceSettingsWithoutGyro: Readonly<InterferenceSettings> = {
  ...defaultInterferenceSettings,
  fieldShare: 0.2,
  dipDeg: 10,
  jumpUt: 8,
  innovationSigmas: Infinity,
  // Nothing tells a magnet carried with the phone from a new place: wait longer before believing it.
  newNormalAfterS: 30,
};

export type InterferenceReason = 'field-strength' | 'dip' | 'sudden-change' | 'heading-innovation' | null;

/** One magnetometer reading as the judge sees it (one object, reused by the caller). */
export interface FieldReading {
  tMs: number;
  /** |B| through the calibration, µT, and its dip below the horizontal, degrees. */
  fieldUt: number;
  dipDeg: number;
  /** What the attitude's own uncertainty adds to the dip gate, degrees. */
  dipSlackDeg: number;
  /** Whether the tilt is good enough now for the dip to teach the local field. */
  dipTrusted: boolean;
  /** The model's strength (µT) and inclination (degrees) at the position, or NaN without one. */
  modelFieldUt: number;
  modelDipDeg: number;
  /** Whether a gyroscope carries the heading now. */
  gyro: boolean;
  /** With a gyroscope: |innovation| in σ of what the filter expects, and in degrees; NaN without. */
  innovationSigmas: number;
  innovationDeg: number;
  /** The heading's own 1σ, degrees (NaN without a gyroscope). */
  headingSdDeg: number;
  /** Whether the heading may be verified now (the attitude has settled since it started). */
  verifiable: boolean;
}

export function createFieldReading(): FieldReading {
  return {
    tMs: 0,
    fieldUt: 0,
    dipDeg: 0,
    dipSlackDeg: 0,
    dipTrusted: false,
    modelFieldUt: NaN,
    modelDipDeg: NaN,
    gyro: false,
    innovationSigmas: NaN,
    innovationDeg: NaN,
    headingSdDeg: NaN,
    verifiable: false,
  };
}

export interface InterferenceState {
  readonly settings: InterferenceSettings;
  readonly settingsWithoutGyro: InterferenceSettings;
  /** The local field: strength (µT, NaN until a reading seeds it), dip (degrees), clean readings learned from. */
  localFieldUt: number;
  localDipDeg: number;
  localReadings: number;
  /** Since when it has been learned (seeded, or relearned after a calibration change), ms. */
  localSinceTMs: number;
  /** Whether the dip has been learned from a trusted tilt at least once. */
  localDipKnown: boolean;
  /**
   * How much clean readings scatter about the local field (strength µT², dip deg²): a building's
   * field varies from place to place, and a calibration's residual varies with the orientation;
   * either bends the heading too, by about as much.
   */
  localFieldVarUt2: number;
  localDipVarDeg2: number;
  /** |B| over the last second, µT. */
  averageFieldUt: number;
  /** The last reading was not the local field (or not the Earth's at all). */
  lastReadingOffLocal: boolean;
  lastTMs: number;
  /** The field is distrusted now: `fieldDisturbed`, or a heading innovation that has lasted a moment. */
  disturbed: boolean;
  reason: InterferenceReason;
  /** The field itself (strength, dip, a sudden change) is not the local one, or was not a moment ago. */
  fieldDisturbed: boolean;
  fieldReason: InterferenceReason;
  /** This reading began a disturbance after a clean stretch, which had begun at `cleanSinceTMs`. */
  onset: boolean;
  cleanSinceTMs: number;
  /** Whether the field may correct the heading now. */
  use: boolean;
  /**
   * Whether the field is close enough to the local one (within a third of the gates) to say
   * anything about the gyroscope's bias: a field creeping away (a hard iron warming, a car
   * door slowly closing) turns the heading steadily, exactly as a biased gyroscope would.
   */
  steady: boolean;
  /** The heading was found to be the wrong one: the field is to set it (widen its uncertainty first). */
  realign: boolean;
  lastBadTMs: number;
  /** When this disturbance began, ms. */
  sinceTMs: number;
  /** Since when the field has sat away from the local one (steadily), ms, and at what strength. */
  offSinceTMs: number;
  offFieldUt: number;
  /** The local field before the last new normal (NaN when there was none), in case that was a disturbance after all. */
  previousFieldUt: number;
  previousDipDeg: number;
  /** Since when a clean field has disagreed with the heading, ms. */
  disagreeSinceTMs: number;
  /** Since when field and heading have agreed closely, ms; a heading is verified after `verifyAfterS`. */
  agreeSinceTMs: number;
  verified: boolean;
  /** The heading has agreed with a clean field at least once since it was started. */
  agreedOnce: boolean;
}

export function createInterference(settings: Partial<InterferenceSettings> = {}, withoutGyro: Partial<InterferenceSettings> = {}): InterferenceState {
  return {
    settings: { ...defaultInterferenceSettings, ...settings },
    settingsWithoutGyro: { ...defaultInterferenceSettingsWithoutGyro, ...withoutGyro },
    localFieldUt: NaN,
    localDipDeg: NaN,
    localReadings: 0,
    localSinceTMs: -Infinity,
    localDipKnown: false,
    localFieldVarUt2: 0,
    localDipVarDeg2: 0,
    averageFieldUt: NaN,
    lastReadingOffLocal: false,
    lastTMs: -Infinity,
    disturbed: false,
    reason: null,
    steady: false,
    fieldDisturbed: false,
    fieldReason: null,
    onset: false,
    cleanSinceTMs: -Infinity,
    use: false,
    realign: false,
    lastBadTMs: -Infinity,
    sinceTMs: 0,
    offSinceTMs: Infinity,
    offFieldUt: NaN,
    previousFieldUt: NaN,
    previousDipDeg: NaN,
    disagreeSinceTMs: Infinity,
    agreeSinceTMs: Infinity,
    verified: false,
    agreedOnce: false,
  };
}

/** Earth's surface field ranges over about 22–67 µT (the WMM's extremes, South Atlantic to the magnetic poles). */
const EARTH_MIN_UT = 22;
const EARTH_MAX_UT = 67;

/** Whether a field could be the Earth's here at all (the wide bound: the model, else Earth's range). */
function sane(st: InterferenceSettings, r: FieldReading): InterferenceReason {
  if (Number.isFinite(r.modelFieldUt) && r.modelFieldUt > 0) {
    if (Math.abs(r.fieldUt - r.modelFieldUt) > st.sanityFieldShare * r.modelFieldUt) return 'field-strength';
    if (Number.isFinite(r.modelDipDeg) && Math.abs(r.dipDeg - r.modelDipDeg) > st.sanityDipDeg + r.dipSlackDeg) return 'dip';
    return null;
  }
  return r.fieldUt < EARTH_MIN_UT || r.fieldUt > EARTH_MAX_UT ? 'field-strength' : null;
}

function seed(s: InterferenceState, r: FieldReading): void {
  s.localSinceTMs = r.tMs;
  s.localFieldVarUt2 = 0;
  s.localDipVarDeg2 = 0;
  s.localFieldUt = r.fieldUt;
  s.localDipDeg = r.dipDeg;
  s.localDipKnown = r.dipTrusted;
  s.localReadings = 1;
}

/** Judges one reading: sets `disturbed`, `reason`, `onset`, `use` and `realign`; returns `disturbed`. */
export function judgeInterference(s: InterferenceState, r: FieldReading): boolean {
  const st = r.gyro ? s.settings : s.settingsWithoutGyro;
  const tMs = r.tMs;
  const dtS = (tMs - s.lastTMs) / 1000;
  s.lastTMs = tMs;
  s.onset = false;
  s.realign = false;
  let reason = sane(st, r);
  // The short average, for sudden changes: it follows every reading, bad or not.
  if (!Number.isFinite(s.averageFieldUt) || !(dtS > 0) || dtS > AVERAGE_STEP.maxStepS) s.averageFieldUt = r.fieldUt;
  const jumped = Math.abs(r.fieldUt - s.averageFieldUt) > st.jumpUt;
  s.averageFieldUt += lowPassGain(dtS, st.averageTimeConstantS, AVERAGE_STEP) * (r.fieldUt - s.averageFieldUt);
  // The local field is seeded by the first field that could be the Earth's here; learned quickly
  // at first (a running mean), a seed caught on a magnet's way past is soon outvoted.
  if (!Number.isFinite(s.localFieldUt) && !reason) seed(s, r);

  let offLocal = false;
  if (!reason && Number.isFinite(s.localFieldUt)) {
    const unsettled = 1 + Math.exp(-(tMs - s.localSinceTMs) / (st.referenceSettleS * 1000));
    if (Math.abs(r.fieldUt - s.localFieldUt) > st.fieldShare * s.localFieldUt * unsettled) reason = 'field-strength';
    else if (s.localDipKnown && Math.abs(r.dipDeg - s.localDipDeg) > st.dipDeg * unsettled + r.dipSlackDeg) reason = 'dip';
    offLocal = reason !== null;
  }
  // A jump back to a field that looks like the local one (or the Earth's, before there is one)
  // from one that did not is a disturbance ending, not one beginning.
  if (jumped && !reason && s.lastReadingOffLocal) {
    s.averageFieldUt = r.fieldUt;
  } else if (jumped && !reason) reason = 'sudden-change';
  s.lastReadingOffLocal = offLocal || (reason !== null && reason !== 'sudden-change');

  // A field that comes back to the local field learned before the last new normal: that was a
  // disturbance taken for a place, and it has ended.
  if (
    offLocal &&
    s.previousFieldUt > 0 &&
    Math.abs(r.fieldUt - s.previousFieldUt) <= (st.fieldShare / 2) * s.previousFieldUt &&
    (!Number.isFinite(s.previousDipDeg) || Math.abs(r.dipDeg - s.previousDipDeg) <= st.dipDeg / 2 + r.dipSlackDeg)
  ) {
    s.localFieldUt = s.previousFieldUt;
    s.localDipDeg = s.previousDipDeg;
    s.localDipKnown = Number.isFinite(s.previousDipDeg);
    s.previousFieldUt = NaN;
    s.offSinceTMs = Infinity;
    offLocal = false;
    reason = null;
  }
  // A field that sits steady away from the local one is the new normal: the phone is somewhere
  // else now. With a gyroscope only if it has turned as the phone does all along (a magnet
  // carried with the phone does not, nor does a bend: it disagrees with the heading), unless it is
  // clearly nearer the model than the local field was: then the local field was the disturbance
  // (the app opened beside a magnet), it takes a moment, and the heading it gave has nothing to defend.
  const innovationBad = r.gyro && !(r.innovationSigmas <= st.newNormalInnovationSigmas);
  const nearerModel =
    Number.isFinite(r.modelFieldUt) &&
    Math.abs(r.fieldUt - r.modelFieldUt) < 0.5 * Math.abs(s.localFieldUt - r.modelFieldUt) &&
    (!s.localDipKnown || !Number.isFinite(r.modelDipDeg) || Math.abs(r.dipDeg - r.modelDipDeg) <= Math.abs(s.localDipDeg - r.modelDipDeg) + st.dipDeg);
  if (offLocal && !jumped && (nearerModel || !innovationBad)) {
    if (s.offSinceTMs === Infinity || Math.abs(r.fieldUt - s.offFieldUt) > st.jumpUt) {
      s.offSinceTMs = tMs;
      s.offFieldUt = r.fieldUt;
    }
    if (tMs - s.offSinceTMs >= (nearerModel ? st.clearAfterS : st.newNormalAfterS) * 1000) {
      const prevField = s.localFieldUt,
        prevDip = s.localDipKnown ? s.localDipDeg : NaN;
      seed(s, r);
      s.previousFieldUt = nearerModel ? NaN : prevField;
      s.previousDipDeg = prevDip;
      s.offSinceTMs = Infinity;
      reason = null;
      // A heading the new field has not confirmed yet is not verified (nor is the bias learned from it).
      s.verified = false;
      if (nearerModel) s.agreedOnce = false;
    }
  } else {
    // Any reading back at the local field, or one that disagrees with the gyroscope, starts the wait again.
    s.offSinceTMs = Infinity;
  }
  reason = judgeInnovation(s, st, r, reason);

  // A field that is not the local one starts a disturbance that lasts until it has been clean for
  // a while. A heading innovation alone only leaves that one reading out: it is not a verdict on
  // the field (the heading may be the one that is off), and the readings that agree must go on
  // correcting it, or a drifting heading would lock itself out.
  const innovationOnly = reason === 'heading-innovation';
  if (reason && !innovationOnly) {
    if (tMs - s.lastBadTMs > st.clearAfterS * 1000) s.onset = true;
    if (!s.fieldDisturbed) s.sinceTMs = tMs;
    s.fieldDisturbed = true;
    s.fieldReason = reason;
    s.lastBadTMs = tMs;
  } else if (s.fieldDisturbed && tMs - s.lastBadTMs > st.clearAfterS * 1000) {
    s.fieldDisturbed = false;
    s.cleanSinceTMs = tMs;
  }
  s.use = !s.fieldDisturbed && !innovationOnly;
  s.steady =
    s.use &&
    Number.isFinite(s.localFieldUt) &&
    Math.abs(r.fieldUt - s.localFieldUt) <= (st.fieldShare / 3) * s.localFieldUt &&
    (!s.localDipKnown || Math.abs(r.dipDeg - s.localDipDeg) <= st.dipDeg / 3 + r.dipSlackDeg);
  s.disturbed = s.fieldDisturbed || (innovationOnly && tMs - s.disagreeSinceTMs > st.clearAfterS * 500);
  s.reason = s.fieldDisturbed ? s.fieldReason : s.disturbed ? 'heading-innovation' : null;
  // Learning the local field: from readings trusted now, quickly at first (a running mean), then
  // with the time constant, so that walking from room to room is followed.
  if (s.use && !reason && Number.isFinite(s.localFieldUt)) {
    s.localReadings++;
    const k = Math.max(1 / s.localReadings, lowPassGain(dtS, st.referenceTimeConstantS, CLAMP_TO_1S));
    const dB = r.fieldUt - s.localFieldUt;
    s.localFieldUt += k * dB;
    s.localFieldVarUt2 += k * (dB * dB - s.localFieldVarUt2);
    if (r.dipTrusted) {
      if (!s.localDipKnown) {
        s.localDipDeg = r.dipDeg;
        s.localDipKnown = true;
      } else {
        const dDip = r.dipDeg - s.localDipDeg;
        s.localDipDeg += k * dDip;
        s.localDipVarDeg2 += k * (dDip * dDip - s.localDipVarDeg2);
      }
    }
  }
  return s.disturbed;
}

/**
 * The heading innovation, judged only on a heading measurement that otherwise looks clean
 * (`reason` null): a disagreement leaves the reading out; one that lasts past the wait realigns
 * the heading; lasting agreement verifies it. Returns the reason the reading is left out, if any.
 */
function judgeInnovation(s: InterferenceState, st: InterferenceSettings, r: FieldReading, reasonIn: InterferenceReason): InterferenceReason {
  const tMs = r.tMs;
  let reason = reasonIn;
  if (r.gyro && Number.isFinite(r.headingSdDeg) && r.headingSdDeg > st.unverifyHeadingSdDeg) s.verified = false;
  // The heading innovation, judged only on a field that otherwise looks clean.
  if (!reason && r.gyro && Number.isFinite(r.innovationSigmas)) {
    // Hysteresis: once the field disagrees, it must clearly agree again (within two thirds of the
    // gate) before it is used; a bend just inside the gate would otherwise slip one reading
    // through, pull the heading a little its way, and the next would pass more easily.
    const disagreeing = s.disagreeSinceTMs !== Infinity;
    if (r.innovationSigmas > (disagreeing ? (2 / 3) * st.innovationSigmas : st.innovationSigmas)) {
      if (s.disagreeSinceTMs === Infinity) s.disagreeSinceTMs = tMs;
      const waitS = s.verified ? st.realignVerifiedAfterS : s.agreedOnce ? st.realignAfterS : 0;
      if (tMs - s.disagreeSinceTMs < waitS * 1000) reason = 'heading-innovation';
      else {
        s.realign = true;
        s.verified = false;
        s.disagreeSinceTMs = Infinity;
      }
    } else {
      s.disagreeSinceTMs = Infinity;
      s.agreedOnce = true;
    }
    if (!reason && r.verifiable && r.innovationSigmas <= st.verifySigmas) {
      if (s.agreeSinceTMs === Infinity) s.agreeSinceTMs = tMs;
      if (tMs - s.agreeSinceTMs >= st.verifyAfterS * 1000) s.verified = true;
    } else {
      s.agreeSinceTMs = Infinity;
    }
  } else {
    s.agreeSinceTMs = Infinity;
  }

  return reason;
}

/** A new attitude (the gyroscope came back, the worker restarted): nothing about it is verified yet. */
export function forgetHeadingVerification(s: InterferenceState): void {
  s.verified = false;
  s.agreedOnce = false;
  s.disagreeSinceTMs = Infinity;
  s.agreeSinceTMs = Infinity;
}

/**
 * The calibration in use changed: the strengths and dips judged so far were measured through
 * the old one, so a step to the next reading is the model's, not the world's. `forget`: the old
 * one was none at all, so what was learned through it means nothing.
 */
/** After a calibration change the local field counts as learned from this many readings: wide gates, quick learning, not a restart. */
const RELEARN_READINGS = 20;

export function restartFieldHistory(s: InterferenceState, forget = false): void {
  s.averageFieldUt = NaN;
  if (forget) {
    s.localFieldUt = NaN;
    s.localDipKnown = false;
  }
  // The local field is kept but relearned, with the gates wide meanwhile: a new calibration
  // changes |B| by a few per cent, and forgetting it would let a disturbance seed it afresh.
  s.localReadings = Math.min(s.localReadings, RELEARN_READINGS);
  s.localSinceTMs = s.lastTMs;
  s.offSinceTMs = Infinity;
  s.disturbed = false;
  s.fieldDisturbed = false;
  s.reason = null;
  s.lastBadTMs = -Infinity;
}
