/**
 * The engine's edge for readings: what a reading must look like to be used. A reading that
 * fails is skipped and counted, never repaired; the engine's state says why.
 */

export type SkipReason =
  | 'non-finite'
  | 'zero-vector'
  | 'out-of-range'
  | 'time-backwards'
  /** The magnetometer has sent bit-identical readings for seconds: a real one has noise. */
  | 'frozen'
  /** A position the model cannot answer for, a screen angle that is not 0/90/180/270. */
  | 'bad-position'
  | 'bad-angle';

export interface ReadingCheckSettings {
  /** A magnetometer reading longer than this is saturated or broken, µT. */
  maxFieldUt: number;
  /** An accelerometer reading longer than this is a shock, not gravity, m/s². */
  maxAccelMs2: number;
  /**
   * A reading this far behind the last one is not a glitch but a clock that was reset (or a
   * bogus reading far ahead that came before it): start the stream's clock again, ms.
   */
  clockResetMs: number;
  /** Identical magnetometer readings for this long mean a frozen sensor, ms. */
  frozenAfterMs: number;
}

export const defaultReadingCheckSettings: Readonly<ReadingCheckSettings> = {
  maxFieldUt: 2000,
  maxAccelMs2: 80,
  clockResetMs: 10_000,
  frozenAfterMs: 3000,
};

/**
 * Returns why a vector reading is unusable, or null when it is fine. A reading more than
 * `clockResetMs` behind the last one passes (the caller restarts the stream's clock): otherwise
 * one bogus timestamp far ahead would have every later reading skipped for ever.
 */
export function checkVector(tMs: number, lastTMs: number, x: number, y: number, z: number, maxNorm: number, clockResetMs = Infinity): SkipReason | null {
  if (!Number.isFinite(tMs) || !Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) return 'non-finite';
  if (tMs < lastTMs && lastTMs - tMs <= clockResetMs) return 'time-backwards';
  const n2 = x * x + y * y + z * z;
  if (n2 === 0) return 'zero-vector';
  if (n2 > maxNorm * maxNorm) return 'out-of-range';
  return null;
}

/**
 * A real magnetometer has noise: one that repeats a value bit for bit for `frozenAfterMs` has
 * stopped measuring (a driver that keeps sending its last value).
 */
export interface FrozenCheck {
  readonly last: Float64Array;
  sameSinceTMs: number;
}

export function createFrozenCheck(): FrozenCheck {
  return { last: new Float64Array([NaN, NaN, NaN]), sameSinceTMs: -Infinity };
}

export function resetFrozenCheck(f: FrozenCheck): void {
  f.sameSinceTMs = -Infinity;
}

/** Notes a reading; returns whether the sensor is frozen now. */
export function isFrozen(f: FrozenCheck, tMs: number, x: number, y: number, z: number, frozenAfterMs: number): boolean {
  const l = f.last;
  if (x === l[0] && y === l[1] && z === l[2]) return tMs - f.sameSinceTMs > frozenAfterMs;
  l[0] = x;
  l[1] = y;
  l[2] = z;
  f.sameSinceTMs = tMs;
  return false;
}
