/**
 * The gain of a first-order low-pass filter over one step: x += gain · (reading − x), with
 * gain = 1 − e^(−Δt/τ), so that the filter forgets at the same rate in seconds whatever the
 * sensor's rate. What a step that is not an ordinary one does (a gap in the readings, no time at
 * all, a clock gone back) differs by what is filtered, so each filter names its rule.
 */

/** How a low-pass filter treats a step that is not an ordinary one. */
export interface StepRule {
  /** A step longer than this is a gap, s (Infinity: no step is). */
  readonly maxStepS: number;
  /** Whether a step of exactly `maxStepS` is still an ordinary one. */
  readonly maxIncluded: boolean;
  /** The gain after a gap: 1 starts afresh from the reading, 0 leaves the filter as it was, NaN takes the step as `maxStepS` long. */
  readonly gapGain: number;
  /** The gain of a step of no time, or of a clock gone back (and of the first reading, Δt = NaN). */
  readonly noStepGain: number;
}

/** Every step of some time counts, however long; a step of none changes nothing. */
export const EVERY_STEP: StepRule = { maxStepS: Infinity, maxIncluded: true, gapGain: 1, noStepGain: 0 };

/** A filter whose past means nothing after a second without readings (or across a clock reset) starts afresh. */
export const RESTART_AFTER_1S: StepRule = { maxStepS: 1, maxIncluded: false, gapGain: 1, noStepGain: 1 };

/** Steps longer than a second count as one second (a slow average that must not jump after a pause). */
export const CLAMP_TO_1S: StepRule = { maxStepS: 1, maxIncluded: true, gapGain: NaN, noStepGain: 0 };

/** A filter that starts afresh after a gap longer than `maxGapS` (or across a clock reset). */
export function restartAfter(maxGapS: number): StepRule {
  return { maxStepS: maxGapS, maxIncluded: false, gapGain: 1, noStepGain: 1 };
}

/**
 * The gain for a step of `dtS` seconds with time constant `tauS`: 1 − e^(−Δt/τ), in [0, 1].
 * Without a rule the step is taken as it is (the caller has dealt with gaps).
 */
export function lowPassGain(dtS: number, tauS: number, rule?: StepRule): number {
  if (rule) {
    if (!(dtS > 0)) return rule.noStepGain;
    if (dtS > rule.maxStepS || (dtS === rule.maxStepS && !rule.maxIncluded)) {
      if (!Number.isNaN(rule.gapGain)) return rule.gapGain;
      dtS = rule.maxStepS;
    }
  }
  return 1 - Math.exp(-dtS / tauS);
}
