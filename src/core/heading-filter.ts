/**
 * Heading low-pass filters. Both run on timestamps (the sensors are uneven: Chrome gives the
 * magnetometer at 10 Hz and the accelerometer at 60 Hz, with jitter), never on sample counts,
 * and both take the short way across the 0/360 seam by filtering the unwrapped angle.
 *
 * - `an4248`: the application note's filter, ψ ← ψ + α·wrap180(ψin − ψ), with α = 1 − e^(−Δt/τ)
 *   so that τ means the same at any rate.
 * - `adaptive` (the default): long at rest, short in a turn. A fast companion filter (τ ≈ 0.1 s)
 *   watches for motion against the noise it has measured at rest; while the phone is still, the
 *   shown heading becomes the running mean of everything since it stopped (its time constant
 *   grows with the time at rest, up to `maxRestTimeConstantS`), so the jitter keeps falling the
 *   longer the phone is held; as soon as the fast filter moves away by more than
 *   `motionSigma` of its own noise, the shown heading follows it. The noise is measured, not
 *   assumed, so the filter smooths more where the horizontal field is weak (high latitudes).
 *   The numbers that chose it are in the README.
 */
import { angleDiffDeg, wrap360 } from './angles';

export type HeadingFilterKind = 'an4248' | 'adaptive';

export interface HeadingFilterSettings {
  kind: HeadingFilterKind;
  /** an4248: time constant, s. */
  timeConstantS: number;
  /** adaptive: time constant of the fast companion (and of the heading while turning), s. */
  fastTimeConstantS: number;
  /** adaptive: longest time constant at rest, s; bounds how slowly a real drift is followed. */
  maxRestTimeConstantS: number;
  /** adaptive: how many standard deviations of its noise the fast filter may move before it counts as a turn. */
  motionSigma: number;
  /** adaptive: floor of the per-reading noise, degrees (keeps a noise-free source from freezing the detector). */
  noiseFloorDeg: number;
  /** adaptive: per-reading noise assumed before any has been measured, degrees. */
  initialNoiseDeg: number;
  /**
   * adaptive: the fast companion also tracks the turn rate (an α-β tracker), so a steady turn,
   * such as walking round a corner, is followed without the lag of a plain low-pass.
   */
  trackRate: boolean;
  /** adaptive: at rest the tracked rate decays with this time constant, s, so noise cannot build a drift. */
  restRateTimeConstantS: number;
  /** adaptive: the tracked rate's bound, deg/s (a fast hand-held spin is about 360°/s). */
  maxRateDegS: number;
  /** A gap longer than this (s) restarts the filter at the new reading instead of gliding. */
  maxGapS: number;
}

export const defaultHeadingFilterSettings: Readonly<HeadingFilterSettings> = {
  kind: 'adaptive',
  timeConstantS: 0.5,
  fastTimeConstantS: 0.12,
  maxRestTimeConstantS: 4,
  motionSigma: 4,
  noiseFloorDeg: 0.1,
  initialNoiseDeg: 1.5,
  trackRate: true,
  restRateTimeConstantS: 0.3,
  maxRateDegS: 400,
  maxGapS: 2,
};

export interface HeadingFilterState {
  settings: HeadingFilterSettings;
  started: boolean;
  lastTMs: number;
  /** Filtered heading, unwrapped (may leave [0, 360)); read it through `filteredHeadingDeg`. */
  headingDeg: number;
  /** adaptive: the fast companion, unwrapped. */
  fastDeg: number;
  /** adaptive: time since the last detected motion, s. */
  restS: number;
  /** adaptive: measured variance of one reading about the fast filter, deg². */
  noiseVarDeg2: number;
  /** adaptive: the fast companion's turn rate, deg/s. */
  rateDegS: number;
}

export function createHeadingFilter(settings: Partial<HeadingFilterSettings> = {}): HeadingFilterState {
  const s = { ...defaultHeadingFilterSettings, ...settings };
  return { settings: s, started: false, lastTMs: 0, headingDeg: 0, fastDeg: 0, restS: 0, noiseVarDeg2: s.initialNoiseDeg ** 2, rateDegS: 0 };
}

/** Forgets the heading (not the measured noise): the next reading starts afresh. */
export function resetHeadingFilter(f: HeadingFilterState): void {
  f.started = false;
  f.restS = 0;
}

/**
 * Feeds one heading (degrees, any range) at time `tMs`; returns the filtered heading in [0, 360).
 * Non-finite input leaves the state alone.
 */
export function updateHeadingFilter(f: HeadingFilterState, tMs: number, headingDeg: number): number {
  if (!Number.isFinite(headingDeg) || !Number.isFinite(tMs)) return filteredHeadingDeg(f);
  const s = f.settings;
  const dtS = (tMs - f.lastTMs) / 1000;
  if (!f.started || dtS > s.maxGapS || dtS < 0) {
    f.started = true;
    f.lastTMs = tMs;
    f.headingDeg = wrap360(headingDeg);
    f.fastDeg = f.headingDeg;
    f.restS = 0;
    f.rateDegS = 0;
    return f.headingDeg;
  }
  f.lastTMs = tMs;
  if (dtS === 0) return filteredHeadingDeg(f);
  if (s.kind === 'an4248') {
    f.headingDeg += (1 - Math.exp(-dtS / s.timeConstantS)) * angleDiffDeg(headingDeg, f.headingDeg);
  } else {
    const aFast = 1 - Math.exp(-dtS / s.fastTimeConstantS);
    const predicted = f.fastDeg + f.rateDegS * dtS;
    const dFast = angleDiffDeg(headingDeg, predicted);
    f.fastDeg = predicted + aFast * dFast;
    // Benedict-Bordner: β = α² / (2 − α) for the rate.
    if (s.trackRate) {
      // A jump no turn explains (over 90° between readings) resets the rate instead of feeding
      // it, and the rate stays within what a hand does: otherwise, at 10 Hz, the tracker can lock
      // onto an aliased spin and never let go.
      const rate = Math.abs(dFast) > 90 ? 0 : f.rateDegS + ((aFast * aFast) / (2 - aFast) / dtS) * dFast;
      f.rateDegS = Math.max(-s.maxRateDegS, Math.min(s.maxRateDegS, rate));
    }
    // Standard deviation of the fast filter's output at rest, from the per-reading noise.
    const sigmaFast = Math.sqrt(Math.max(f.noiseVarDeg2, s.noiseFloorDeg ** 2) * (aFast / (2 - aFast)));
    const gap = angleDiffDeg(f.fastDeg, f.headingDeg);
    if (Math.abs(gap) > s.motionSigma * sigmaFast) {
      // Turning: follow the fast filter and start the rest clock again.
      f.restS = 0;
      f.headingDeg = f.fastDeg;
    } else {
      f.restS += dtS;
      f.rateDegS *= Math.exp(-dtS / s.restRateTimeConstantS);
      // Running mean since the phone stopped (α = Δt / time at rest), never longer than the cap.
      const tau = Math.min(s.maxRestTimeConstantS, f.restS);
      f.headingDeg += Math.min(1, dtS / tau) * angleDiffDeg(headingDeg, f.headingDeg);
      // Learn the noise only at rest, over a few seconds, and robustly (one innovation counts
      // for at most 3σ): a jump the detector missed must not inflate the noise.
      const capDeg2 = 9 * Math.max(f.noiseVarDeg2, s.noiseFloorDeg ** 2);
      f.noiseVarDeg2 += (1 - Math.exp(-dtS / 3)) * (Math.min(dFast * dFast, capDeg2) - f.noiseVarDeg2);
    }
  }
  // Keep the unwrapped values bounded so precision never erodes over hours of turning.
  if (f.headingDeg >= 3600 || f.headingDeg <= -3600) {
    const shift = f.headingDeg - wrap360(f.headingDeg);
    f.headingDeg -= shift;
    f.fastDeg -= shift;
  }
  return filteredHeadingDeg(f);
}

export function filteredHeadingDeg(f: HeadingFilterState): number {
  return wrap360(f.headingDeg);
}
