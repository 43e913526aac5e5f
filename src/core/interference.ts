/**
 * Magnetic interference: is the field the magnetometer measures the Earth's? Each reading's
 * strength is compared with the strength expected (the WMM's at the position, else the
 * calibration's fitted strength, else Earth's 22-67 µT), its dip (the angle below the
 * horizontal, from gravity) with the WMM's inclination, and its change since the last reading
 * with what turning the phone can do (a turning phone's |B| barely changes; a magnet going by
 * changes it fast). A disturbance starts at once and ends only after the field has been clean
 * for a while, so a heading is not trusted again on one lucky reading.
 */

export interface InterferenceSettings {
  /** |B| may differ from the expected strength by this share. */
  fieldShare: number;
  /** The dip may differ from the WMM's inclination by this many degrees. */
  dipDeg: number;
  /** |B| this far from its own average over the last seconds is a magnet or a car, not a turn, µT. */
  jumpUt: number;
  /** Time constant of that average, s. */
  averageTimeConstantS: number;
  /**
   * With a gyroscope: the field may disagree with the heading the gyroscope carried by this much
   * (a turn the gyroscope did not see is a field that moved), degrees.
   */
  innovationDeg: number;
  /**
   * ... unless it has disagreed, with a field that otherwise looks clean, for this long: then
   * the heading, not the field, is what was wrong (it started inside a disturbance), s. A
   * heading that has been confirmed by a clean field (`verifyAfterS` of agreement) waits
   * `realignVerifiedAfterS` instead: a lasting disturbance must not take over a good heading.
   */
  realignAfterS: number;
  realignVerifiedAfterS: number;
  verifyAfterS: number;
  /** Clean for this long before the field is trusted again, s. */
  clearAfterS: number;
}

/**
 * Two sets, because a false alarm costs differently. With a gyroscope, distrusting the field
 * costs little (the gyroscope carries the heading), so the gates are tight, and the dip is
 * measured against the fused attitude's up, which walking does not shake. Without one, a false
 * alarm freezes the heading, so only a gross disturbance counts. Chosen on the Nexus 5 walks
 * (README: clean walks flagged 0-4% of the time with the gyroscope, the disturbed walk 42%).
 */
export const defaultInterferenceSettings: Readonly<InterferenceSettings> = {
  fieldShare: 0.2,
  dipDeg: 10,
  jumpUt: 5,
  averageTimeConstantS: 2,
  innovationDeg: 15,
  realignAfterS: 5,
  realignVerifiedAfterS: 30,
  verifyAfterS: 5,
  clearAfterS: 1,
};
export const defaultInterferenceSettingsWithoutGyro: Readonly<InterferenceSettings> = {
  fieldShare: 0.25,
  dipDeg: 15,
  jumpUt: 8,
  averageTimeConstantS: 2,
  innovationDeg: Infinity,
  realignAfterS: 5,
  realignVerifiedAfterS: 30,
  verifyAfterS: 5,
  clearAfterS: 1,
};

export type InterferenceReason = 'field-strength' | 'dip' | 'sudden-change' | 'heading-innovation' | null;

export interface InterferenceState {
  readonly settings: InterferenceSettings;
  readonly settingsWithoutGyro: InterferenceSettings;
  disturbed: boolean;
  reason: InterferenceReason;
  /** When the field last looked disturbed, ms. */
  lastBadTMs: number;
  /** When this disturbance began, ms. */
  sinceTMs: number;
  /** Since when the only complaint has been the heading innovation, ms. */
  innovationSinceTMs: number;
  /** Since when field and heading have agreed, ms; a heading is verified after `verifyAfterS`. */
  agreeSinceTMs: number;
  verified: boolean;
  /**
   * The heading has agreed with a clean field at least once since it was started. One that never
   * has (it was started inside a disturbance) has nothing to defend: the first clean field sets it.
   */
  agreedOnce: boolean;
  /** The field has been let in to correct the heading, until they agree closely again. */
  realigning: boolean;
  /** |B| averaged over the last seconds (clean readings only), µT. */
  averageFieldUt: number;
  lastTMs: number;
}

export function createInterference(settings: Partial<InterferenceSettings> = {}, withoutGyro: Partial<InterferenceSettings> = {}): InterferenceState {
  return { settings: { ...defaultInterferenceSettings, ...settings }, settingsWithoutGyro: { ...defaultInterferenceSettingsWithoutGyro, ...withoutGyro }, disturbed: false, reason: null, lastBadTMs: -Infinity, sinceTMs: 0, innovationSinceTMs: Infinity, agreeSinceTMs: Infinity, verified: false, agreedOnce: false, realigning: false, averageFieldUt: NaN, lastTMs: -Infinity };
}

/** Judges one reading; returns whether the field is to be distrusted now. */
export function judgeInterference(
  s: InterferenceState, tMs: number, fieldUt: number, dipDeg: number, expectedFieldUt: number | null, expectedDipDeg: number | null, gyro: boolean,
  innovationDeg: number | null = null,
  /** Whether the heading may be verified now (the attitude has settled since it was started). */
  verifiable = true,
): boolean {
  const st = gyro ? s.settings : s.settingsWithoutGyro;
  let reason: InterferenceReason = null;
  if (expectedFieldUt !== null && expectedFieldUt > 0) {
    if (Math.abs(fieldUt - expectedFieldUt) > st.fieldShare * expectedFieldUt) reason = 'field-strength';
  } else if (fieldUt < 22 || fieldUt > 67) {
    reason = 'field-strength';
  }
  if (!reason && expectedDipDeg !== null && Math.abs(dipDeg - expectedDipDeg) > st.dipDeg) reason = 'dip';
  const dtS = (tMs - s.lastTMs) / 1000;
  s.lastTMs = tMs;
  if (!Number.isFinite(s.averageFieldUt) || !(dtS > 0) || dtS > 5) {
    // Seeded only by a reading that looks like the Earth's: a disturbed first reading (the app
    // opened beside a magnet) would make the clean field after it look like a sudden change.
    s.averageFieldUt = reason ? NaN : fieldUt;
  } else {
    const innovationBad = gyro && innovationDeg !== null && Math.abs(innovationDeg) > st.innovationDeg;
    if (!reason && Math.abs(fieldUt - s.averageFieldUt) > st.jumpUt) {
      reason = 'sudden-change';
      // A step that lasts (and passes the other checks) is the new normal, not a magnet going
      // by, unless the gyroscope says the field's direction moved too.
      if (tMs - s.sinceTMs > 3000 && s.reason === 'sudden-change' && !innovationBad) s.averageFieldUt = fieldUt;
    }
    // The average follows clean readings only, so a lasting disturbance does not become "normal".
    if (!reason) s.averageFieldUt += (1 - Math.exp(-dtS / st.averageTimeConstantS)) * (fieldUt - s.averageFieldUt);
  }
  const innovationAbs = innovationDeg === null ? 0 : Math.abs(innovationDeg);
  if (s.realigning && (!gyro || reason || innovationAbs < st.innovationDeg / 3)) s.realigning = false;
  if (!reason && gyro && !s.realigning && innovationAbs > st.innovationDeg) {
    if (s.innovationSinceTMs === Infinity) s.innovationSinceTMs = tMs;
    const wait = (s.verified ? st.realignVerifiedAfterS : s.agreedOnce ? st.realignAfterS : 0) * 1000;
    if (tMs - s.innovationSinceTMs < wait) reason = 'heading-innovation';
    else { s.verified = false; s.realigning = true; } // the field corrects the heading, to be confirmed again
  } else if (!reason && !s.realigning && innovationAbs < (2 / 3) * st.innovationDeg) {
    // Only clear agreement restarts the wait: a heading off by about the gate, with noise
    // carrying the innovation back and forth across it, would otherwise never be realigned.
    s.innovationSinceTMs = Infinity;
  }
  if (!reason && gyro && innovationAbs <= st.innovationDeg) s.agreedOnce = true;
  // A heading confirmed by a clean field agreeing closely (within a third of the gate) for a while is verified.
  if (!reason && gyro && verifiable && innovationDeg !== null && Math.abs(innovationDeg) <= st.innovationDeg / 3) {
    if (s.agreeSinceTMs === Infinity) s.agreeSinceTMs = tMs;
    if (tMs - s.agreeSinceTMs >= st.verifyAfterS * 1000) s.verified = true;
  } else {
    s.agreeSinceTMs = Infinity;
  }
  if (reason) {
    if (!s.disturbed) s.sinceTMs = tMs;
    s.disturbed = true;
    s.reason = reason;
    s.lastBadTMs = tMs;
  } else if (s.disturbed && tMs - s.lastBadTMs > st.clearAfterS * 1000) {
    s.disturbed = false;
    s.reason = null;
  }
  return s.disturbed;
}

/** A new attitude (the gyroscope came back, the worker restarted): nothing about it is verified yet. */
export function forgetHeadingVerification(s: InterferenceState): void {
  s.verified = false;
  s.agreedOnce = false;
  s.realigning = false;
  s.innovationSinceTMs = Infinity;
  s.agreeSinceTMs = Infinity;
}

/** The field is let in to a heading that never agreed with a clean one: set the heading from it, whole. */
export function takesHeadingWhole(s: InterferenceState): boolean {
  return s.realigning && !s.agreedOnce;
}

/**
 * The calibration in use changed: the strengths and dips judged so far were measured through
 * the old one, so a step between them and the next reading is the model's, not the world's.
 */
export function restartFieldHistory(s: InterferenceState): void {
  s.averageFieldUt = NaN;
  s.disturbed = false;
  s.reason = null;
  s.lastBadTMs = -Infinity;
}
