/**
 * Readings refused at the edge must not leave the last heading on screen as if nothing had
 * happened: a magnetometer that saturates, reads zeros, sends NaN, runs its clock backwards or
 * reports in the wrong unit gives no heading within a second, with the reason. One refused
 * reading among good ones is a glitch and only counted; a run of them is a fault.
 *
 * Wrong units are told by size: the Earth's field is 22–67 µT everywhere, so a magnetometer
 * reading about a thousand times that is in nT, one about a hundredth of it in gauss; gravity is
 * 9.81 m/s², so an accelerometer steady near 1 is in g.
 */
import { G } from '../gravity';
import type { NoHeadingReason } from '../engine-state';
import type { SkipReason } from '../reading-check';

export interface RefusalSettings {
  /** Refused magnetometer readings spanning this long (by their own times) mean no heading, ms ... */
  blankAfterMs: number;
  /** ... or this many of them in a row, whatever their times say. */
  blankAfterReadings: number;
  /** |B| between these multiples of the expected field is a unit error (nT for µT). */
  nanoteslaRatio: [number, number];
  /** |B| between these multiples of the expected field is a unit error (gauss for µT). */
  gaussRatio: [number, number];
  /** The field expected where no model answers: the middle of the Earth's range, µT. */
  typicalFieldUt: number;
  /** |a| between these multiples of g, held, is an accelerometer reporting in g ... */
  accelInGRatio: [number, number];
  /** ... held for this many readings and this long, both (a swing passes through 1/9.81 g for a moment), ms. */
  accelInGReadings: number;
  accelInGMs: number;
}

export const defaultRefusalSettings: Readonly<RefusalSettings> = {
  // Half a second, or five readings (Chrome's magnetometer at 10 Hz): said well within a second.
  blankAfterMs: 500,
  blankAfterReadings: 5,
  nanoteslaRatio: [200, 5000],
  gaussRatio: [0.002, 0.05],
  typicalFieldUt: 45,
  accelInGRatio: [0.06, 0.16],
  accelInGReadings: 10,
  accelInGMs: 1000,
};

export interface Refusals {
  readonly settings: Readonly<RefusalSettings>;
  /** The refused magnetometer readings in a row: how many, the first one's time (NaN if it had none), the latest reason. */
  count: number;
  sinceTMs: number;
  reason: NoHeadingReason | null;
  /** Accelerometer readings in a row whose size says "g": how many, since when (judged over a second and ten readings). */
  accelInG: number;
  accelInGSinceTMs: number;
}

export function createRefusals(settings: Partial<RefusalSettings> = {}): Refusals {
  return { settings: { ...defaultRefusalSettings, ...settings }, count: 0, sinceTMs: NaN, reason: null, accelInG: 0, accelInGSinceTMs: NaN };
}

/** The field a reading is measured against: the model's at the position (`modelUt`), else the middle of the Earth's range, µT. */
export function expectedFieldUt(s: Readonly<RefusalSettings>, modelUt: number): number {
  return modelUt > 0 ? modelUt : s.typicalFieldUt;
}

/** Whether a field far weaker than the Earth's (`modelUt`, or the typical one) is the Earth's in gauss: refused as out of range. */
export function tooWeakForTheEarth(s: Readonly<RefusalSettings>, fieldUt: number, modelUt: number): boolean {
  return fieldUt < s.gaussRatio[1] * expectedFieldUt(s, modelUt);
}

/** Whether a field of `fieldUt` is one the Earth's (`expectedUt`) in another unit. */
export function fieldUnitError(s: Readonly<RefusalSettings>, fieldUt: number, expectedUt: number): boolean {
  const ratio = fieldUt / expectedFieldUt(s, expectedUt);
  return (ratio >= s.nanoteslaRatio[0] && ratio <= s.nanoteslaRatio[1]) || (ratio >= s.gaussRatio[0] && ratio <= s.gaussRatio[1]);
}

/** The reason a refused magnetometer reading gives for no heading. */
export function refusalReason(s: Readonly<RefusalSettings>, why: SkipReason, fieldUt: number, expectedUt: number): NoHeadingReason {
  switch (why) {
    case 'non-finite':
      return 'magnetometer-not-a-number';
    case 'zero-vector':
      return 'zero-magnetometer';
    case 'time-backwards':
      return 'time-backwards';
    default:
      return fieldUnitError(s, fieldUt, expectedUt) ? 'likely-unit-error' : 'saturated-magnetometer';
  }
}

/** Notes a refused magnetometer reading; returns whether the run of them now means no heading. */
export function noteRefused(r: Refusals, tMs: number, reason: NoHeadingReason): boolean {
  if (r.count === 0 || !Number.isFinite(r.sinceTMs)) r.sinceTMs = Number.isFinite(tMs) ? tMs : NaN;
  r.count++;
  r.reason = reason;
  const spanMs = Number.isFinite(tMs) && Number.isFinite(r.sinceTMs) ? Math.abs(tMs - r.sinceTMs) : 0;
  return r.count >= r.settings.blankAfterReadings || spanMs >= r.settings.blankAfterMs;
}

/**
 * Whether a run of refused readings has lasted long enough by another stream's clock (`tMs`): a
 * sensor whose readings stop changing sends no more of them (the Generic Sensor API reports a
 * reading only when it changes), so one refused reading and silence must end the heading too.
 */
export function refusedRunLasted(r: Refusals, tMs: number): boolean {
  return r.count > 0 && Number.isFinite(r.sinceTMs) && tMs - r.sinceTMs >= r.settings.blankAfterMs;
}

/** A magnetometer reading was used: the run of refusals is over. */
export function clearRefused(r: Refusals): void {
  r.count = 0;
  r.sinceTMs = NaN;
  r.reason = null;
}

/** Notes an accelerometer reading's size; returns whether it has said "g, not m/s²" for long enough. */
export function noteAccelSize(r: Refusals, tMs: number, normMs2: number): boolean {
  const s = r.settings,
    ratio = normMs2 / G;
  if (!(ratio >= s.accelInGRatio[0] && ratio <= s.accelInGRatio[1])) {
    r.accelInG = 0;
    r.accelInGSinceTMs = NaN;
    return false;
  }
  if (r.accelInG === 0) r.accelInGSinceTMs = tMs;
  r.accelInG++;
  return accelInG(r, tMs);
}

/**
 * Whether the accelerometer has been reporting in g (its readings near 1/9.81 of gravity) for
 * long enough: a second and ten readings both, since a running phone's swing passes through that
 * size for a moment (at 200 Hz ten readings are only 50 ms).
 */
export function accelInG(r: Refusals, tMs: number): boolean {
  return r.accelInG >= r.settings.accelInGReadings && tMs - r.accelInGSinceTMs >= r.settings.accelInGMs;
}
