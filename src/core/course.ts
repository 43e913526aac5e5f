/**
 * The GNSS course: where the position is going, from the receiver's own velocity
 * (`coords.heading`, degrees from true north, and `coords.speed`). Moving fast (a car, a
 * bicycle) it is a better heading than a compass riding in a steel box; slow or stopped it is
 * noise. A course counts as reliable once the speed has stayed above the threshold for a few
 * seconds and the fix is fresh.
 */

export interface CourseSettings {
  /** Below this the course is not trusted, m/s (18 km/h: a bicycle, a car in town). */
  minSpeedMps: number;
  /** The speed must have held for this long, s. */
  holdS: number;
  /** A course older than this is stale, ms. */
  maxAgeMs: number;
}

export const defaultCourseSettings: Readonly<CourseSettings> = { minSpeedMps: 5, holdS: 3, maxAgeMs: 3000 };

export interface CourseState {
  readonly settings: CourseSettings;
  courseDeg: number;
  speedMps: number;
  tMs: number;
  fastSinceTMs: number;
}

export function createCourse(settings: Partial<CourseSettings> = {}): CourseState {
  return { settings: { ...defaultCourseSettings, ...settings }, courseDeg: NaN, speedMps: 0, tMs: -Infinity, fastSinceTMs: Infinity };
}

/** A fix's velocity (NaN where the receiver gives none: the fix is still a fix); returns false for a broken one. */
export function updateCourse(s: CourseState, tMs: number, speedMps: number, courseDeg: number): boolean {
  // NaN is a receiver that gives no velocity (`speed: null`): a fix without a course, not a bad reading.
  if (!Number.isFinite(tMs) || speedMps < 0 || speedMps === Infinity || speedMps === -Infinity) return false;
  s.tMs = tMs;
  s.speedMps = speedMps;
  const fast = speedMps >= s.settings.minSpeedMps && Number.isFinite(courseDeg);
  if (fast) {
    s.courseDeg = ((courseDeg % 360) + 360) % 360;
    if (s.fastSinceTMs === Infinity) s.fastSinceTMs = tMs;
  } else {
    s.fastSinceTMs = Infinity;
  }
  return true;
}

/** The reliable course at time tMs, or null. */
export function reliableCourseDeg(s: CourseState, tMs: number): number | null {
  if (tMs - s.tMs > s.settings.maxAgeMs || s.fastSinceTMs === Infinity) return null;
  return s.tMs - s.fastSinceTMs >= s.settings.holdS * 1000 ? s.courseDeg : null;
}

/** The course's own error, degrees: a receiver's velocity is good to ~0.3 m/s, so the faster the better. */
export function courseAccuracyDeg(speedMps: number): number {
  return Math.max(1, ((Math.atan2(0.3, Math.max(speedMps, 0.1)) * 180) / Math.PI) * 2);
}
