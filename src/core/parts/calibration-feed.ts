/**
 * The calibration in use and what feeds the background calibrator: which raw readings may teach
 * it (not a magnet's), when it solves, and a new fit taken into use (the judge's history and
 * the doubt it left are then measured through the old one, and dropped).
 */
import { dropCarriedDoubt } from '../accuracy';
import { Calibrator, type CalibratorSettings, toCalibration } from '../calibration/calibrator';
import { type MagCalibration, copyCalibration, createIdentityCalibration } from '../calibration/model';
import { gravitySettling } from '../gravity';
import { restartFieldHistory } from '../interference';
import { CLAMP_TO_1S, lowPassGain } from '../low-pass';
import type { EngineParts } from './parts';

export interface CalibrationFeedSettings {
  /** A reading teaches the calibration only within this share of the local field's strength (when both are known). */
  sampleShare: number;
  /** The time constant of the share of readings whose strength is off the local field, s. */
  offShareTauS: number;
  /** Off for more than this share of the time, the calibration is what is wrong (a new case), not a magnet. */
  newCaseShare: number;
  /** The least hard-iron error a calibration is credited with, µT, however small its fit error. */
  minResidualUt: number;
  /**
   * Hard-iron error assumed to remain when no calibration has been fitted, µT: the browser's
   * `Magnetometer` is already calibrated by the OS, to about this (Android's hub: ~5 µT bound).
   */
  uncalibratedResidualUt: number;
}

export const defaultCalibrationFeedSettings: Readonly<CalibrationFeedSettings> = {
  sampleShare: 0.1,
  offShareTauS: 30,
  newCaseShare: 0.6,
  minResidualUt: 0.3,
  uncalibratedResidualUt: 2,
};

export interface CalibrationFeed {
  readonly settings: Readonly<CalibrationFeedSettings>;
  calibration: MagCalibration;
  /** The background calibrator (null when turned off). */
  readonly calibrator: Calibrator | null;
  /** Share of recent readings whose strength was off the local field, and when last noted. */
  offShare: number;
  offShareTMs: number;
}

export function createCalibrationFeed(
  background: boolean,
  calibrator: Partial<CalibratorSettings>,
  settings: Partial<CalibrationFeedSettings> = {},
): CalibrationFeed {
  return {
    settings: { ...defaultCalibrationFeedSettings, ...settings },
    calibration: createIdentityCalibration(),
    calibrator: background ? new Calibrator(calibrator) : null,
    offShare: 0,
    offShareTMs: -Infinity,
  };
}

/** Puts `cal` into use (a copy). What looked disturbed was measured through the old one: neither the verdict nor its doubt carries over. */
export function useCalibration(p: EngineParts, cal: MagCalibration): void {
  const f = p.feed;
  const wasNone = f.calibration.quality === 'none';
  f.calibration = copyCalibration(cal);
  p.state.calibration = cal.quality;
  p.state.calibrationVersion++;
  // (A field still disturbed is judged afresh at once.)
  restartFieldHistory(p.interference, wasNone);
  dropCarriedDoubt(p.accuracy);
}

/** Offers a raw reading to the background calibration, and solves when that is due. */
export function feedCalibration(p: EngineParts, tMs: number, x: number, y: number, z: number): void {
  const cal = p.feed.calibrator,
    st = p.state,
    gr = p.gravity;
  if (!cal || !gr.have) return;
  const g = gr.g;
  if (cal.add(tMs, x, y, z, g[0], g[1], g[2])) {
    st.calibrationSamples = cal.buffer.size;
    st.calibrationCoverage = cal.buffer.coverage();
  }
  if (cal.due(tMs)) {
    const changed = cal.step(tMs, st.field ? st.field.totalIntensityUt : null);
    st.calibrationRefusal = cal.lastRefusal?.reason ?? null;
    if (changed && cal.current) useCalibration(p, toCalibration(cal.current));
  }
}

/**
 * Whether this reading must not teach the calibration: with a calibration in use and a local
 * field known, a strength further from it than `sampleShare` (stricter than the interference
 * gate: one reading in a magnet's field can pass that by chance and would bend the next fit), a
 * flagged jump, or without a gyroscope a flagged field while gravity is still settling (the dip
 * of a magnet carried with a tumbling phone gives it away, but only against a gravity that has
 * caught up). Unless the strength has been off for most of the last half minute: then the
 * calibration itself is what is wrong (a new case), and the samples are needed.
 */
export function keepFromCalibration(p: EngineParts, tMs: number): boolean {
  const f = p.feed,
    it = p.interference,
    st = p.state,
    s = f.settings;
  if (f.calibration.quality === 'none' || !Number.isFinite(it.localFieldUt)) return false;
  const off = Math.abs(st.fieldUt - it.localFieldUt) > s.sampleShare * it.localFieldUt;
  f.offShare += lowPassGain((tMs - f.offShareTMs) / 1000, s.offShareTauS, CLAMP_TO_1S) * ((off ? 1 : 0) - f.offShare);
  f.offShareTMs = tMs;
  if (f.offShare > s.newCaseShare) return false;
  return off || (it.fieldDisturbed && (it.fieldReason === 'sudden-change' || (!st.fused && gravitySettling(p.gravity, tMs))));
}

/** The calibration's residual, as a hard-iron error in the horizontal field, µT. */
export function calibrationResidualUt(f: CalibrationFeed): number {
  const cal = f.calibration,
    s = f.settings;
  return cal.quality === 'none' ? s.uncalibratedResidualUt : Math.max(s.minResidualUt, (cal.fitErrorPercent / 100) * cal.fieldStrengthUt);
}
