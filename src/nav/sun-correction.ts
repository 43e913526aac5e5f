/**
 * What a kept sun correction may be. A sighting measures a compass that is a few degrees off; a
 * correction beyond these bounds is not a sighting's (a damaged or planted value, or a compass
 * that needs calibrating, not correcting), and is never applied. Pure.
 */
export interface SunCorrection {
  offsetDeg: number;
  uncertaintyDeg: number;
  takenMs: number;
}

/** A compass further off than this needs calibrating, not a correction. */
export const MAX_CORRECTION_DEG = 20;
/** A sighting's own uncertainty is never above this (see sun-check.ts: 2° by the edge at 60° is 4°, plus the scatter's 5°). */
export const MAX_CORRECTION_UNCERTAINTY_DEG = 20;
/** A correction older than a year is from another season of the field and, likely, another calibration. */
export const MAX_CORRECTION_AGE_MS = 365.25 * 24 * 3600_000;
/** A clock set a little back after a sighting is not a correction from the future. */
const CLOCK_SLACK_MS = 10 * 60_000;

const day = (ms: number) => (Number.isFinite(ms) && Math.abs(ms) < 8.64e15 ? new Date(ms).toISOString().slice(0, 10) : 'an unreadable date');

/** Why a correction cannot be applied now, in words for the user; null when it can. */
export function correctionProblem(c: SunCorrection, nowMs: number): string | null {
  const size = Number.isFinite(c.offsetDeg) ? `${c.offsetDeg >= 0 ? '+' : '−'}${Math.abs(c.offsetDeg).toFixed(1)}°` : 'an unreadable size';
  if (!(Math.abs(c.offsetDeg) <= MAX_CORRECTION_DEG))
    return `is ${size}, more than a sighting corrects (±${MAX_CORRECTION_DEG}°); calibrate the compass instead`;
  if (!(c.uncertaintyDeg > 0 && c.uncertaintyDeg <= MAX_CORRECTION_UNCERTAINTY_DEG))
    return `has an uncertainty of ${Number.isFinite(c.uncertaintyDeg) ? `${c.uncertaintyDeg}°` : 'no readable value'}, which no sighting has`;
  if (!(c.takenMs <= nowMs + CLOCK_SLACK_MS)) return `is dated ${day(c.takenMs)}, in the future`;
  if (!(nowMs - c.takenMs <= MAX_CORRECTION_AGE_MS)) return `was taken ${day(c.takenMs)}, more than a year ago`;
  return null;
}
