/**
 * When each stream last gave a reading the engine used, and how old the context of a heading
 * may be. A stream's clock that jumps back far (a reset sensor clock) restarts every filter.
 */

export interface ReadingAgeSettings {
  /** An accelerometer reading older than this is too stale to tilt-compensate with, ms. */
  maxGravityAgeMs: number;
  /** A gyroscope reading older than this at a heading measurement means there is no gyroscope now, ms. */
  maxGyroAgeMs: number;
  /** Between heading measurements the gyroscope turns the drawn heading, for up to this many gyroscope ages. */
  measurementGapGyroAges: number;
  /**
   * A gyroscope older than `maxGyroAgeMs` but not older than this at a platform heading is late,
   * not gone: its readings come by another channel than the platform's, and a loaded page can
   * deliver them out of step. The platform heading then waits (the gyroscope carries the drawn
   * one) rather than restarting the attitude from it, which would take a bend whole, ms.
   */
  lateGyroMs: number;
}

export const defaultReadingAgeSettings: Readonly<ReadingAgeSettings> = {
  maxGravityAgeMs: 1000,
  maxGyroAgeMs: 250,
  measurementGapGyroAges: 4,
  lateGyroMs: 1000,
};

export interface ReadingClocks {
  readonly settings: Readonly<ReadingAgeSettings>;
  magTMs: number;
  accelTMs: number;
  gyroTMs: number;
  orientationTMs: number;
  /** The last heading measurement the fusion took (a field or a platform heading), ms. */
  measurementTMs: number;
  /** The previous heading measurement's time, for the step its noise is stretched over, ms. */
  noiseStepTMs: number;
}

export function createReadingClocks(settings: Partial<ReadingAgeSettings> = {}): ReadingClocks {
  return {
    settings: { ...defaultReadingAgeSettings, ...settings },
    magTMs: -Infinity,
    accelTMs: -Infinity,
    gyroTMs: -Infinity,
    orientationTMs: -Infinity,
    measurementTMs: -Infinity,
    noiseStepTMs: -Infinity,
  };
}

/** The step since the previous heading measurement (at most a second), s; notes this one. */
export function noiseStepS(c: ReadingClocks, tMs: number): number {
  const dtS = Math.min(1, (tMs - c.noiseStepTMs) / 1000);
  c.noiseStepTMs = tMs;
  return dtS;
}

/** Whether the gyroscope has read lately enough to be fused at time tMs. */
export function gyroFresh(c: ReadingClocks, tMs: number): boolean {
  return tMs - c.gyroTMs <= c.settings.maxGyroAgeMs;
}

/** Whether the gyroscope is late at tMs (older than it may be to fuse, not so old that it is gone). */
export function gyroLate(c: ReadingClocks, tMs: number): boolean {
  const ageMs = tMs - c.gyroTMs;
  return ageMs > c.settings.maxGyroAgeMs && ageMs <= c.settings.lateGyroMs;
}

/** Whether the gyroscope may still turn the drawn heading at tMs, so long after the last heading measurement. */
export function withinMeasurementGap(c: ReadingClocks, tMs: number): boolean {
  return tMs - c.measurementTMs < c.settings.maxGyroAgeMs * c.settings.measurementGapGyroAges;
}

/** A stream's clock went back far: every stream's clock starts again (the engine restarts its filters). */
export function restartClocks(c: ReadingClocks): void {
  c.magTMs = -Infinity;
  c.gyroTMs = -Infinity;
  c.orientationTMs = -Infinity;
}
