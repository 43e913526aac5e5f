/**
 * Which of the platform's headings the fusion believes, on the default paths.
 *
 * A platform's fused heading (Android's rotation vector, iOS's CoreMotion) is bent by the same
 * magnets as the raw field, and drifts where its own fusion loses track (CoreMotion while
 * running), but the page cannot see the field to judge it. What it can see is the gyroscope, which
 * no magnet bends: a platform heading that turned while the phone did not is wrong. So each
 * platform heading is judged by its innovation against where the gyroscope carried the heading,
 * in σ of what the filter expects (its own uncertainty, which grows while it rides through, and
 * the platform's scatter):
 *
 * - beyond `innovationSigmas` it is left out, and once one was, the next must be within
 *   `reentrySigmas` to be believed again (a bend just inside the gate cannot pull the heading its
 *   way reading by reading);
 * - a heading not yet verified that keeps disagreeing was the wrong one (iOS's first half second
 *   is an arbitrary heading; a start inside a disturbance): it is realigned once the disagreement
 *   has lasted as long as the agreement before it, `realignAfterS` at most;
 * - a verified heading (agreement within `verifySigmas` for `verifyAfterS`) is never realigned by
 *   a wait: a platform that stays bent, or keeps drifting, is ridden through until the filter's own
 *   uncertainty has grown enough to take it back in. Measured on the tyrex walks, waiting
 *   (x-io style) took over good headings with bent platform ones for longer than it saved.
 *
 * Nothing here allocates or throws.
 */
import { CLAMP_TO_1S, RESTART_AFTER_1S, lowPassGain } from './low-pass';

export interface PlatformJudgeSettings {
  innovationSigmas: number;
  reentrySigmas: number;
  realignAfterS: number;
  verifyAfterS: number;
  verifySigmas: number;
  /** A disturbance (readings left out) ends after this long without one, s. */
  clearAfterS: number;
  /**
   * The disagreement's growth: the platform's heading may move against the gyroscope's turns by
   * at most `growthGateDeg` within any `growthWindowS` (a bend that ramps in, reading by reading
   * inside the gate); while it does, and for `growthWindowS` after, it is left out.
   * Off by default (`gateGrowth`): on the 31 tyrex walks it made 10 walks worse than the judge
   * without it by more than 0.3° (Jakob_iPhone5_Dist_Texting 17 → 43°) for 6 better
   * (Guillaume_iPhone4S_Dist_Texting 15 → 5°), which fails the do-no-harm rule the defaults are
   * chosen by (docs/algorithms/platform-judge.md). Kept for the next design, which has to tell a
   * ramping bend from a platform's own correction.
   */
  gateGrowth: boolean;
  growthWindowS: number;
  growthGateDeg: number;
  /**
   * A platform heading left out that has since been steady against the gyroscope (its offset from
   * the gyroscope-carried heading within `steadyBandDeg`) for as long as the heading it disagrees
   * with had been agreed with, at least `takeAfterMinS` and at most `takeAfterS`, is taken: a wrong
   * start or a wrong verdict undone. A return to the level it replaced (within `steadyBandDeg`)
   * is taken back at once: a bend that ended.
   * Off by default (`takeSteady`): on the tyrex walks it made 4 walks worse by more than 0.3°
   * (Jakob_iPhone5_Dist_AR 18 → 29°, Guillaume_iPhone4S_NoDist_RunningHand 13 → 20°) for 4
   * better (Guillaume_iPhone5_Dist_Texting 27 → 16°): it fails the do-no-harm rule
   * (docs/algorithms/platform-judge.md). Kept for the next design, as above.
   */
  takeSteady: boolean;
  takeAfterMinS: number;
  takeAfterS: number;
  steadyBandDeg: number;
  /** The offset is low-passed with this time constant before its growth is judged (timing between the streams in a fast turn), s. */
  offsetSmoothingS: number;
  /**
   * The growth gate is at least this many times the offset's own scatter about its low-pass
   * (a platform whose heading jitters against the gyroscope, Android's in a fast turn), whose
   * mean square is kept over `scatterTimeConstantS`.
   */
  growthScatterSigmas: number;
  scatterTimeConstantS: number;
}

export const defaultPlatformJudgeSettings: Readonly<PlatformJudgeSettings> = {
  innovationSigmas: 3,
  reentrySigmas: 2,
  realignAfterS: 3,
  verifyAfterS: 5,
  verifySigmas: 2,
  clearAfterS: 1,
  gateGrowth: false,
  growthWindowS: 3,
  growthGateDeg: 15,
  takeSteady: false,
  takeAfterMinS: 12,
  takeAfterS: 15,
  steadyBandDeg: 6,
  offsetSmoothingS: 0.5,
  growthScatterSigmas: 4,
  scatterTimeConstantS: 20,
};

/** The offset's history: one sample every this long, ms, and how many are kept. */
const HISTORY_STEP_MS = 250;
const HISTORY_SLOTS = 256;

export interface PlatformJudgeState {
  readonly settings: PlatformJudgeSettings;
  /** The verdict on the last reading: use it; take it whole (the heading was the wrong one); a disturbance began; one is going on. */
  use: boolean;
  realign: boolean;
  onset: boolean;
  disturbed: boolean;
  /** The last reading left out, and when this disturbance began, ms. */
  lastOutTMs: number;
  sinceTMs: number;
  /** Since when the platform has disagreed with the fused heading, and agreed with it, ms. */
  disagreeSinceTMs: number;
  agreeSinceTMs: number;
  /** It has agreed at all since the start, for how long in all (ms), and is verified. */
  agreedOnce: boolean;
  agreedForMs: number;
  verified: boolean;
  lastTMs: number;
  /**
   * The platform's heading less the gyroscope-only heading, rad, unwrapped: constant while both
   * are right, moving when the platform bends or is corrected (or the gyroscope drifts). It moves
   * by the innovation's change between the end of one platform reading and the next.
   */
  offsetRad: number;
  /** The offset low-passed (rad): what its history keeps; the offset's mean square scatter about it, rad². */
  smoothOffsetRad: number;
  offsetScatterRad2: number;
  /** The innovation left after the last reading's corrections (NaN: none yet), and when the offset last moved, ms. */
  innovationAfterRad: number;
  lastOffsetTMs: number;
  /** The offset sampled every HISTORY_STEP_MS: times (ms) and values (rad), a ring. */
  readonly historyTMs: Float64Array;
  readonly historyRad: Float64Array;
  historyHead: number;
  historyCount: number;
  /** The offset moved beyond the growth gate within the last window. */
  moving: boolean;
  /** A steady platform level that disagrees (rad, in the offset's terms) and since when (ms; Infinity: none). */
  candidateRad: number;
  candidateSinceTMs: number;
  /** The level a take replaced (rad; NaN: none) and how long it had been agreed with, ms. */
  previousRad: number;
  previousAgreedMs: number;
  /** The filter's own level in the offset's terms (the fused heading less the gyroscope-only one), rad. */
  levelRad: number;
}

export function createPlatformJudge(settings: Partial<PlatformJudgeSettings> = {}): PlatformJudgeState {
  return {
    settings: { ...defaultPlatformJudgeSettings, ...settings },
    use: false,
    realign: false,
    onset: false,
    disturbed: false,
    lastOutTMs: -Infinity,
    sinceTMs: -Infinity,
    disagreeSinceTMs: Infinity,
    agreeSinceTMs: Infinity,
    agreedOnce: false,
    agreedForMs: 0,
    verified: false,
    lastTMs: -Infinity,
    offsetRad: 0,
    smoothOffsetRad: 0,
    offsetScatterRad2: 0,
    innovationAfterRad: NaN,
    lastOffsetTMs: -Infinity,
    historyTMs: new Float64Array(HISTORY_SLOTS),
    historyRad: new Float64Array(HISTORY_SLOTS),
    historyHead: 0,
    historyCount: 0,
    moving: false,
    candidateRad: 0,
    candidateSinceTMs: Infinity,
    previousRad: NaN,
    previousAgreedMs: 0,
    levelRad: 0,
  };
}

/** A new attitude: nothing about it is known yet. */
export function resetPlatformJudge(s: PlatformJudgeState): void {
  s.use = s.realign = s.onset = s.disturbed = false;
  s.lastOutTMs = -Infinity;
  s.sinceTMs = -Infinity;
  s.disagreeSinceTMs = Infinity;
  s.agreeSinceTMs = Infinity;
  s.agreedOnce = false;
  s.agreedForMs = 0;
  s.verified = false;
  s.lastTMs = -Infinity;
  s.offsetRad = 0;
  s.innovationAfterRad = NaN;
  s.historyCount = 0;
  s.moving = false;
  s.candidateSinceTMs = Infinity;
  s.previousRad = NaN;
  s.previousAgreedMs = 0;
}

/**
 * How far apart the platform's level and the drawn heading's stand, degrees (0: no conflict):
 * while the platform is left out, or stands steady elsewhere, its distance from the heading
 * drawn; after a take, the distance to the level it replaced until the new one has been agreed
 * with for as long as the old one was.
 */
export function platformConflictDeg(s: PlatformJudgeState): number {
  const deg = 180 / Math.PI;
  // Where the drawn heading stands now, once this reading's corrections are made.
  const drawnRad = Number.isFinite(s.innovationAfterRad) ? s.offsetRad - s.innovationAfterRad : s.levelRad;
  if (!s.use || s.candidateSinceTMs !== Infinity) return Math.abs(s.offsetRad - drawnRad) * deg;
  if (Number.isFinite(s.previousRad)) return Math.abs(s.previousRad - drawnRad) * deg;
  return 0;
}

/** The innovation before this reading's corrections: the offset moves by its change since the last one. */
export function noteInnovationBefore(s: PlatformJudgeState, tMs: number, innovationRad: number): void {
  if (!Number.isFinite(innovationRad)) return;
  if (Number.isFinite(s.innovationAfterRad)) {
    s.offsetRad += wrapPi(innovationRad - s.innovationAfterRad);
    const dtS = (tMs - s.lastOffsetTMs) / 1000;
    s.smoothOffsetRad += lowPassGain(dtS, s.settings.offsetSmoothingS, RESTART_AFTER_1S) * (s.offsetRad - s.smoothOffsetRad);
    // Its scatter, each deviation clipped at three of its σ so that a bend does not widen the gate it is judged by.
    const d = s.offsetRad - s.smoothOffsetRad,
      clip = 9 * Math.max(s.offsetScatterRad2, 1e-6);
    s.offsetScatterRad2 += lowPassGain(dtS, s.settings.scatterTimeConstantS, CLAMP_TO_1S) * (Math.min(d * d, clip) - s.offsetScatterRad2);
  } else {
    s.offsetRad = s.smoothOffsetRad = innovationRad;
    s.offsetScatterRad2 = 0;
    s.historyCount = 0;
  }
  s.lastOffsetTMs = tMs;
  s.innovationAfterRad = innovationRad;
  const n = s.historyCount;
  const last = n > 0 ? s.historyTMs[(s.historyHead + n - 1) % HISTORY_SLOTS] : -Infinity;
  if (n > 0 && tMs - last < HISTORY_STEP_MS && tMs >= last) return;
  const at = (s.historyHead + n) % HISTORY_SLOTS;
  if (n === HISTORY_SLOTS) s.historyHead = (s.historyHead + 1) % HISTORY_SLOTS;
  else s.historyCount++;
  s.historyTMs[at] = tMs;
  s.historyRad[at] = s.smoothOffsetRad;
}

/** The innovation left once this reading's corrections are made (NaN when there is none). */
export function noteInnovationAfter(s: PlatformJudgeState, innovationRad: number): void {
  s.innovationAfterRad = innovationRad;
}

/** How far (deg) the offset has ranged over the last `windowS`, and whether the history spans it. */
function offsetRangeDeg(s: PlatformJudgeState, tMs: number, windowS: number): number {
  let lo = s.smoothOffsetRad,
    hi = s.smoothOffsetRad,
    spans = false;
  for (let i = s.historyCount - 1; i >= 0; i--) {
    const at = (s.historyHead + i) % HISTORY_SLOTS;
    if (s.historyTMs[at] < tMs - windowS * 1000) {
      spans = true;
      break;
    }
    const v = s.historyRad[at];
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return spans ? ((hi - lo) * 180) / Math.PI : NaN;
}

function wrapPi(x: number): number {
  return x - 2 * Math.PI * Math.round(x / (2 * Math.PI));
}

/**
 * Judges one platform heading by its innovation in σ; `verifiable`: the attitude has settled
 * enough for agreement to mean something. Sets `use`, `realign`, `onset`, `disturbed`.
 */
export function judgePlatform(s: PlatformJudgeState, tMs: number, innovationSigmas: number, innovationRad: number, verifiable: boolean): void {
  const st = s.settings;
  const dtMs = Number.isFinite(s.lastTMs) && tMs > s.lastTMs ? Math.min(1000, tMs - s.lastTMs) : 0;
  s.lastTMs = tMs;
  const disagreeing = s.disagreeSinceTMs !== Infinity;
  s.realign = false;
  s.levelRad = s.offsetRad - innovationRad;
  // The growth over the window (NaN until the history spans it: no verdict from it yet).
  // Judged once the heading is verified: before, a disagreement is the start's to settle (realignAfterS).
  s.moving =
    st.gateGrowth &&
    s.verified &&
    offsetRangeDeg(s, tMs, st.growthWindowS) > Math.max(st.growthGateDeg, (st.growthScatterSigmas * Math.sqrt(s.offsetScatterRad2) * 180) / Math.PI);
  const band = (st.steadyBandDeg * Math.PI) / 180;
  if (s.moving) s.candidateSinceTMs = Infinity;
  if (!s.moving && Number.isFinite(s.previousRad) && Math.abs(s.smoothOffsetRad - s.previousRad) <= band && s.agreedForMs < s.previousAgreedMs) {
    // Back where it was before a take, which had been agreed with for longer: the take was a bend's.
    take(s, tMs);
    s.agreedForMs = s.previousAgreedMs;
    s.previousRad = NaN;
  } else if (!s.moving && innovationSigmas <= (disagreeing ? st.reentrySigmas : st.innovationSigmas)) {
    s.use = true;
    s.disagreeSinceTMs = Infinity;
    s.candidateSinceTMs = Infinity;
    s.agreedOnce = true;
    s.agreedForMs += dtMs;
    if (s.agreedForMs >= s.previousAgreedMs) s.previousRad = NaN;
  } else {
    if (s.disagreeSinceTMs === Infinity) s.disagreeSinceTMs = tMs;
    if (!s.moving && s.candidateSinceTMs === Infinity) s.candidateSinceTMs = tMs;
    s.candidateRad = s.smoothOffsetRad;
    const steadyMs = tMs - s.candidateSinceTMs;
    const waitMs = !s.verified
      ? Math.min(st.realignAfterS * 1000, s.agreedForMs)
      : st.takeSteady
        ? Math.min(st.takeAfterS * 1000, Math.max(st.takeAfterMinS * 1000, s.agreedForMs))
        : Infinity;
    s.use = !s.moving && (s.verified ? steadyMs : tMs - s.disagreeSinceTMs) >= waitMs;
    if (s.use) {
      if (s.verified) {
        s.previousRad = s.levelRad;
        s.previousAgreedMs = s.agreedForMs;
      }
      take(s, tMs);
    }
  }
  if (s.use && !s.realign && verifiable && innovationSigmas <= st.verifySigmas) {
    if (s.agreeSinceTMs === Infinity) s.agreeSinceTMs = tMs;
    if (tMs - s.agreeSinceTMs >= st.verifyAfterS * 1000) s.verified = true;
  } else {
    s.agreeSinceTMs = Infinity;
  }
  s.onset = false;
  if (!s.use) {
    if (tMs - s.lastOutTMs > st.clearAfterS * 1000) {
      s.onset = true;
      s.sinceTMs = tMs;
    }
    s.lastOutTMs = tMs;
  }
  s.disturbed = !s.use && tMs - s.sinceTMs >= 0.5 * st.clearAfterS * 1000;
}

/** The platform's heading taken whole: the one the filter had was the wrong one. */
function take(s: PlatformJudgeState, tMs: number): void {
  s.use = true;
  s.realign = true;
  s.disagreeSinceTMs = Infinity;
  s.candidateSinceTMs = Infinity;
  s.agreedForMs = 0;
  s.levelRad = s.offsetRad;
  void tMs;
}
