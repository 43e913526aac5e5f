/**
 * The magnetometer calibration model of AN4246: calibrated = W⁻¹ (raw − V), with V the
 * hard-iron offset (µT, device frame) and W⁻¹ the symmetric soft-iron correction.
 */

export type CalibrationQuality = 'none' | 'provisional' | 'good';

export interface MagCalibration {
  /** Hard-iron offset V, µT, device frame. */
  offsetUt: Float64Array;
  /** Soft-iron correction W⁻¹, row-major 3×3 (identity for the 4-parameter fit). */
  softIron: Float64Array;
  /** Fitted field strength |B|, µT (0 when unknown). */
  fieldStrengthUt: number;
  fitErrorPercent: number;
  quality: CalibrationQuality;
  /** Which solver found it: 4, 7 or 10 parameters; 0 for none. */
  solver: 0 | 4 | 7 | 10;
  /** Samples the fit used and the share of orientation bins they covered. */
  samplesUsed: number;
  coverage: number;
}

/** A copy that shares no array with the original (what is kept must not change under the keeper). */
export function copyCalibration(c: MagCalibration): MagCalibration {
  return {
    offsetUt: Float64Array.from(c.offsetUt),
    softIron: Float64Array.from(c.softIron),
    fieldStrengthUt: c.fieldStrengthUt,
    fitErrorPercent: c.fitErrorPercent,
    quality: c.quality,
    solver: c.solver,
    samplesUsed: c.samplesUsed,
    coverage: c.coverage,
  };
}

export function createIdentityCalibration(): MagCalibration {
  return {
    offsetUt: new Float64Array(3),
    softIron: new Float64Array([1, 0, 0, 0, 1, 0, 0, 0, 1]),
    fieldStrengthUt: 0,
    fitErrorPercent: 0,
    quality: 'none',
    solver: 0,
    samplesUsed: 0,
    coverage: 0,
  };
}

/** out = W⁻¹ (raw − V). `out` may alias `rawUt`. */
export function applyCalibration(out: Float64Array, rawUt: ArrayLike<number>, cal: MagCalibration): Float64Array {
  const x = rawUt[0] - cal.offsetUt[0];
  const y = rawUt[1] - cal.offsetUt[1];
  const z = rawUt[2] - cal.offsetUt[2];
  const w = cal.softIron;
  out[0] = w[0] * x + w[1] * y + w[2] * z;
  out[1] = w[3] * x + w[4] * y + w[5] * z;
  out[2] = w[6] * x + w[7] * y + w[8] * z;
  return out;
}
