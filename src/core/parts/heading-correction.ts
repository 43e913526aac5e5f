/**
 * Putting the fused attitude's heading right, one way for every measurement (the field, or a
 * platform's heading): the attitude started from a pose, a rewind at a disturbance's onset, a
 * realignment of a heading found wrong, the update, and the confirmation that a trusted
 * measurement has set the heading. Also when a heading is too uncertain to draw.
 */
import { type HeadingInnovation, headingUpdate, initAttitude, loosenHeading, resetAttitude } from '../attitude';
import type { HeadingSource } from '../engine-state';
import { resetHeadingFilter } from '../heading-filter';
import { clearRewind, rewindAttitude } from '../rewind';
import type { EngineParts } from './parts';
import { gyroFresh } from './reading-clocks';

export interface HeadingSettings {
  /** When a disturbance begins, the heading is re-processed from this long before, without the measurement, s. */
  rewindS: number;
  /** A heading whose stated accuracy would be wider than this is no heading: nothing is drawn, degrees. */
  maxAccuracyDeg: number;
  /** A heading too uncertain to draw is the vertical axis's fault when the reference direction's horizontal share is below this (the camera near straight down). */
  verticalShare: number;
  /** The filtered heading's scatter (raw against filtered) is a running mean over about 1/this readings. */
  scatterPerReading: number;
}

export const defaultHeadingSettings: Readonly<HeadingSettings> = {
  rewindS: 2,
  maxAccuracyDeg: 90,
  verticalShare: 0.3,
  scatterPerReading: 0.05,
};

export interface HeadingCorrection {
  readonly settings: Readonly<HeadingSettings>;
  /**
   * Whether the heading has been set by a measurement judged clean: with a gyroscope, since the
   * attitude started; without one, the heading shown (only such a heading is held).
   */
  confirmed: boolean;
  /** When a measurement last set a heading found wrong, ms: a re-processing never goes back beyond it. */
  realignedTMs: number;
  /** The source the fused attitude's heading is drawn as (the attitude is that source's). */
  attitudeSource: HeadingSource;
}

export function createHeadingCorrection(settings: Partial<HeadingSettings> = {}): HeadingCorrection {
  return { settings: { ...defaultHeadingSettings, ...settings }, confirmed: false, realignedTMs: -Infinity, attitudeSource: 'magnetometer' };
}

/**
 * Whether the gyroscope-fused attitude serves `source`'s heading measurement now: the gyroscope
 * has read lately, and the attitude is this source's. Another source's attitude, or one left from
 * before the gyroscope stopped, is dropped here, so that it starts afresh.
 */
export function useGyroAttitude(p: EngineParts, tMs: number, source: HeadingSource): boolean {
  const st = p.state,
    c = p.correction;
  const fuse = p.settings.gyroFusion && gyroFresh(p.clocks, tMs);
  if ((!fuse || c.attitudeSource !== source) && (st.fused || p.attitude.ready)) {
    st.fused = false;
    resetAttitude(p.attitude);
    clearRewind(p.rewind);
    resetHeadingFilter(p.filter);
  }
  c.attitudeSource = source;
  if (fuse) p.clocks.measurementTMs = tMs;
  return fuse;
}

/** Starts the attitude from an up and a north (device frame); false when they are parallel. The caller forgets its judge's verdicts. */
export function startAttitude(p: EngineParts, tMs: number, ux: number, uy: number, uz: number, nx: number, ny: number, nz: number): boolean {
  if (!initAttitude(p.attitude, tMs, ux, uy, uz, nx, ny, nz)) return false;
  clearRewind(p.rewind);
  p.correction.confirmed = false;
  return true;
}

/**
 * At a disturbance's onset: it was already pulling the heading for a while, so the attitude is
 * re-processed without the measurement from `rewindS` before (or `backS`, when the caller knows
 * how long it has been pulling), but never back beyond a realignment (that was a measurement
 * putting a wrong heading right). Returns whether it rewound.
 */
export function rewindAtOnset(p: EngineParts, tMs: number, onset: boolean, backS = p.correction.settings.rewindS): boolean {
  const c = p.correction;
  if (!onset || !rewindAttitude(p.rewind, p.attitude, Math.max(tMs - backS * 1000, c.realignedTMs))) return false;
  p.state.diagnostics.rewinds++;
  return true;
}

/**
 * Takes a trusted measurement. A heading found to be the wrong one (never confirmed, or
 * out-argued by the measurement for long enough: `realign`) is set by it whole, its uncertainty
 * widened first; `learnBias`: whether the gyroscope's bias may learn from this correction.
 */
export function applyHeading(p: EngineParts, tMs: number, inn: HeadingInnovation, sigmaRad: number, realign: boolean, learnBias: boolean): void {
  const c = p.correction;
  if (realign || !c.confirmed) {
    loosenHeading(p.attitude, tMs, Math.abs(inn.innovationRad) + sigmaRad);
    c.realignedTMs = tMs;
  }
  headingUpdate(p.attitude, tMs, inn, sigmaRad, learnBias);
  c.confirmed = true;
}
