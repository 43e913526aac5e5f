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
 *   The numbers that chose it are in docs/algorithms/heading-filter.md.
 *
 * What it learns about the noise, it learns per reading: one reading weighs as one reading of
 * the usual interval however late it comes (after a held stretch the first one comes a second
 * late, and weighing it by its Δt made it count like fifty). A reading after such a pause, or
 * after a jump, restarts the heading and the rate there, keeping the noise. While the host says
 * the tilt is still settling (gravity catching up with a new pose) the filter follows rather
 * than averages: readings of a pose still being measured are not the rest it will settle to.
 */
import { angleDiffDeg, wrap360 } from './angles';
import { lowPassGain } from './low-pass';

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
  /** ... and so does one longer than this many usual intervals (a held stretch), keeping the noise. */
  pauseIntervals: number;
  /** adaptive: the noise is learned over about this long, in usual intervals, s. */
  noiseTimeConstantS: number;
  /** adaptive: a turn a little beyond the gate must last two readings (far beyond it, one). */
  confirmTurn: boolean;
  /** adaptive: a turn goes on while the tracked rate is beyond its noise at rest (and the readings lead the prediction its way). */
  rateContinuesTurn: boolean;
  /**
   * adaptive: while the per-reading scatter is beyond what a still phone's sensor gives (the
   * limit the host passes with each reading: an arm swinging while running, a walker's sway
   * seen 10 times a second), the running mean at rest spans at most this long, s, so that it
   * cannot lag the motion by seconds.
   */
  movingTimeConstantS: number;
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
  pauseIntervals: 4,
  noiseTimeConstantS: 3,
  confirmTurn: true,
  rateContinuesTurn: true,
  movingTimeConstantS: 0.2,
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
  /** The usual interval between readings, s (a running mean that pauses do not enter; NaN until known). */
  intervalS: number;
  /** adaptive: the previous reading was beyond the motion gate (a turn must last two readings unless it is plain). */
  beyond: boolean;
  /** adaptive: turning now; and the tracked rate's variance at rest, (deg/s)²: a turn goes on while the rate is beyond its noise. */
  turning: boolean;
  rateVarDeg2S2: number;
}

export function createHeadingFilter(settings: Partial<HeadingFilterSettings> = {}): HeadingFilterState {
  const s = { ...defaultHeadingFilterSettings, ...settings };
  return {
    settings: s,
    started: false,
    lastTMs: 0,
    headingDeg: 0,
    fastDeg: 0,
    restS: 0,
    noiseVarDeg2: s.initialNoiseDeg ** 2,
    rateDegS: 0,
    intervalS: NaN,
    beyond: false,
    turning: false,
    rateVarDeg2S2: 0,
  };
}

/** Forgets the heading (not the measured noise): the next reading starts afresh. */
export function resetHeadingFilter(f: HeadingFilterState): void {
  f.started = false;
  f.restS = 0;
}

/**
 * Feeds one heading (degrees, any range) at time `tMs`; returns the filtered heading in [0, 360).
 * Non-finite input leaves the state alone. `restNoiseLimitDeg`: the most per-reading scatter a
 * still phone's sensor could give now (the tilt compass's, from its field); beyond it the
 * scatter is motion (`movingTimeConstantS`). None given: no limit.
 */
export function updateHeadingFilter(f: HeadingFilterState, tMs: number, headingDeg: number, settling = false, restNoiseLimitDeg = Infinity): number {
  if (!Number.isFinite(headingDeg) || !Number.isFinite(tMs)) return filteredHeadingDeg(f);
  const s = f.settings;
  const dtS = (tMs - f.lastTMs) / 1000;
  const paused = f.started && Number.isFinite(f.intervalS) && dtS > s.pauseIntervals * f.intervalS && dtS > 0.2;
  // The usual interval, from readings that came as usual (a pause does not enter it).
  if (f.started && dtS > 0 && !paused && dtS <= s.maxGapS) f.intervalS = Number.isFinite(f.intervalS) ? f.intervalS + 0.05 * (dtS - f.intervalS) : dtS;
  if (!f.started || dtS > s.maxGapS || dtS < 0 || paused) {
    f.started = true;
    f.lastTMs = tMs;
    f.headingDeg = wrap360(headingDeg);
    f.fastDeg = f.headingDeg;
    f.restS = 0;
    f.rateDegS = 0;
    f.turning = false;
    f.beyond = false;
    return f.headingDeg;
  }
  f.lastTMs = tMs;
  if (dtS === 0) return filteredHeadingDeg(f);
  if (s.kind === 'an4248') {
    f.headingDeg += lowPassGain(dtS, s.timeConstantS) * angleDiffDeg(headingDeg, f.headingDeg);
  } else {
    const aFast = lowPassGain(dtS, s.fastTimeConstantS);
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
    // A turn: beyond the gate for two readings running, or at once if far beyond it (a single
    // reading a little beyond is the noise's tail, and following it would jump the heading).
    const far = Math.abs(gap) > 2 * s.motionSigma * sigmaFast;
    const over = Math.abs(gap) > s.motionSigma * sigmaFast;
    // Once turning, the heading is the fast filter and the gap only its last step: the turn goes on
    // while the tracked rate is beyond what the noise makes of it at rest.
    // (The rate's noise at rest: as measured, and at least what one reading's noise moves it by.)
    const beta = (aFast * aFast) / (2 - aFast);
    const rateGate = s.motionSigma * Math.max(Math.sqrt(f.rateVarDeg2S2), (Math.sqrt(Math.max(f.noiseVarDeg2, s.noiseFloorDeg ** 2)) * beta) / dtS);
    // (And only while the readings still lead the prediction the rate's way: a turn that has
    // ended leaves the tracker overshooting, and that is not to be followed.)
    const stillTurning = Math.abs(f.rateDegS) > rateGate && dFast * f.rateDegS > 0;
    const moving = f.noiseVarDeg2 > restNoiseLimitDeg * restNoiseLimitDeg;
    const turning = settling || far || (over && (f.beyond || !s.confirmTurn)) || (f.turning && (over || (s.rateContinuesTurn && stillTurning)));
    f.beyond = over;
    f.turning = turning;
    if (turning) {
      // Turning: follow the fast filter and start the rest clock again.
      f.restS = 0;
      f.headingDeg = f.fastDeg;
    } else {
      f.restS += dtS;
      const perReadingRate = lowPassGain(Number.isFinite(f.intervalS) ? f.intervalS : dtS, s.noiseTimeConstantS);
      if (!over) f.rateVarDeg2S2 += perReadingRate * (f.rateDegS * f.rateDegS - f.rateVarDeg2S2);
      f.rateDegS *= Math.exp(-dtS / s.restRateTimeConstantS);
      // Running mean since the phone stopped (α = Δt / time at rest), never longer than the cap.
      const tau = Math.min(s.maxRestTimeConstantS, f.restS, moving ? s.movingTimeConstantS : Infinity);
      f.headingDeg += Math.min(1, dtS / tau) * angleDiffDeg(headingDeg, f.headingDeg);
      learnNoise(f, dtS, dFast);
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

/**
 * Learns the per-reading noise from one innovation of the fast companion: only when no turn is
 * seen (at rest, or while the scatter is motion's), over a few seconds, and robustly (one
 * innovation counts for at most 3σ): a jump the detector missed must not inflate the noise.
 */
function learnNoise(f: HeadingFilterState, dtS: number, dFast: number): void {
  const s = f.settings;
  const capDeg2 = 9 * Math.max(f.noiseVarDeg2, s.noiseFloorDeg ** 2);
  const perReading = lowPassGain(Number.isFinite(f.intervalS) ? f.intervalS : dtS, s.noiseTimeConstantS);
  f.noiseVarDeg2 += perReading * (Math.min(dFast * dFast, capDeg2) - f.noiseVarDeg2);
}

export function filteredHeadingDeg(f: HeadingFilterState): number {
  return wrap360(f.headingDeg);
}
