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

export interface PlatformJudgeSettings {
  innovationSigmas: number;
  reentrySigmas: number;
  realignAfterS: number;
  verifyAfterS: number;
  verifySigmas: number;
  /** A disturbance (readings left out) ends after this long without one, s. */
  clearAfterS: number;
}

export const defaultPlatformJudgeSettings: Readonly<PlatformJudgeSettings> = {
  innovationSigmas: 3,
  reentrySigmas: 2,
  realignAfterS: 3,
  verifyAfterS: 5,
  verifySigmas: 2,
  clearAfterS: 1,
};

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
}

/**
 * Judges one platform heading by its innovation in σ; `verifiable`: the attitude has settled
 * enough for agreement to mean something. Sets `use`, `realign`, `onset`, `disturbed`.
 */
export function judgePlatform(s: PlatformJudgeState, tMs: number, innovationSigmas: number, verifiable: boolean): void {
  const st = s.settings;
  const dtMs = Number.isFinite(s.lastTMs) && tMs > s.lastTMs ? Math.min(1000, tMs - s.lastTMs) : 0;
  s.lastTMs = tMs;
  const disagreeing = s.disagreeSinceTMs !== Infinity;
  s.realign = false;
  if (innovationSigmas <= (disagreeing ? st.reentrySigmas : st.innovationSigmas)) {
    s.use = true;
    s.disagreeSinceTMs = Infinity;
    s.agreedOnce = true;
    s.agreedForMs += dtMs;
  } else {
    if (s.disagreeSinceTMs === Infinity) s.disagreeSinceTMs = tMs;
    const waitMs = s.verified ? Infinity : Math.min(st.realignAfterS * 1000, s.agreedForMs);
    s.use = tMs - s.disagreeSinceTMs >= waitMs;
    if (s.use) {
      s.realign = true;
      s.disagreeSinceTMs = Infinity;
      s.agreedForMs = 0;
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
