/**
 * The stated accuracy's field-mismatch term without a gyroscope (src/core/accuracy.ts; issue #23):
 * the local field's own scatter is free, what lies beyond it is counted at 1.2× its heading error.
 * The known answer is the formula's: asin(e / H) for a field error e across a horizontal field H.
 */
import { describe, expect, it } from 'vitest';
import { createAccuracy, createAccuracyInputs, updateAccuracy } from '../../src/core/accuracy';

/** A flat, clean, calibrated reading in a 20 µT horizontal field, dip 60°, with |B| `fieldUt` against a local 40 µT that scatters by 1 µT. */
function stated(fieldUt: number, fused = false): number {
  const x = createAccuracyInputs();
  Object.assign(x, {
    tMs: 1000,
    residualUt: 0,
    fieldUt,
    horizontalFieldUt: 20,
    dipDeg: 60,
    localFieldUt: 40,
    localDipDeg: 60,
    modelFieldUt: NaN,
    modelDipDeg: NaN,
    horizontalShare: 1,
    fused,
    headingSdDeg: 0,
    innovationDeg: NaN,
    shakeTiltRad: 0,
    directionScatterRad: 0,
    filterNoiseDeg: 0,
    localFieldSdUt: 1,
    localDipSdDeg: 0,
    bendDeg: 0,
    disturbed: false,
    heldS: 0,
    platformScatterDeg: NaN,
  });
  return updateAccuracy(createAccuracy(), x);
}

const asinDeg = (e: number, h: number) => (Math.asin(e / h) * 180) / Math.PI;
/** What the rest adds without a gyroscope: half the scatter's heading error, and the 1° floor. */
const rest2 = (0.5 * asinDeg(1, 20)) ** 2 + 1;

describe('the ± without a gyroscope: the field mismatch beyond its own scatter', () => {
  it('a field within 1.5 σ of the local one adds nothing; beyond it, 1.2 × asin(excess / H)', () => {
    expect(stated(41.5)).toBeCloseTo(Math.sqrt(rest2), 9);
    expect(stated(38.5)).toBeCloseTo(Math.sqrt(rest2), 9);
    // 4 µT off: 2.5 µT beyond the free 1.5 µT, across 20 µT.
    expect(stated(44)).toBeCloseTo(Math.sqrt(rest2 + (1.2 * asinDeg(2.5, 20)) ** 2), 9);
  });

  it('with a gyroscope the share stays half, of the whole mismatch', () => {
    const fused = (b: number) => stated(b, true);
    const floor2 = 4; // the 2° floor with a gyroscope
    expect(fused(44)).toBeCloseTo(Math.sqrt((0.5 * asinDeg(4, 20)) ** 2 + (0.5 * asinDeg(1, 20)) ** 2 + floor2), 9);
  });
});
