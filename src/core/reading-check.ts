/**
 * The engine's edge for readings: what a reading must look like to be used. A reading that
 * fails is skipped and counted, never repaired; the engine's state says why.
 */

export type SkipReason =
  | 'non-finite'
  | 'zero-vector'
  | 'out-of-range'
  | 'time-backwards';

export interface ReadingCheckSettings {
  /** A magnetometer reading longer than this is saturated or broken, µT. */
  maxFieldUt: number;
  /** An accelerometer reading longer than this is a shock, not gravity, m/s². */
  maxAccelMs2: number;
}

export const defaultReadingCheckSettings: Readonly<ReadingCheckSettings> = {
  maxFieldUt: 2000,
  maxAccelMs2: 80,
};

/** Returns why a vector reading is unusable, or null when it is fine. */
export function checkVector(tMs: number, lastTMs: number, x: number, y: number, z: number, maxNorm: number): SkipReason | null {
  if (!Number.isFinite(tMs) || !Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) return 'non-finite';
  if (tMs < lastTMs) return 'time-backwards';
  const n2 = x * x + y * y + z * z;
  if (n2 === 0) return 'zero-vector';
  if (n2 > maxNorm * maxNorm) return 'out-of-range';
  return null;
}
