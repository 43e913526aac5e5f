import { describe, expect, it } from 'vitest';
import { correlatedReadings, gateWidthRad, headingSigmaRad, innovationSigmas, persistentSigma, whiteHeadingNoiseRad } from '../../src/core/measurement-noise';

const RAD = Math.PI / 180;

describe('measurement noise', () => {
  it('an error persisting for a second counts once a second: the same information at 10 Hz and at 100 Hz', () => {
    // n readings of variance σ²·k carry the information of one of σ²·k/n: over one correlation
    // time that is σ² whatever the rate.
    const sigma = 2 * RAD;
    for (const hz of [10, 50, 100, 200]) {
      const dtS = 1 / hz;
      const perReading = persistentSigma(sigma, 1, dtS);
      const readingsPerS = hz;
      expect(perReading ** 2 / readingsPerS).toBeCloseTo(sigma ** 2, 12);
    }
    // Readings further apart than the correlation time are independent.
    expect(correlatedReadings(0.25, 0.5)).toBe(1);
    expect(correlatedReadings(2, 0)).toBe(1);
  });

  it('a white noise across the horizontal field is a heading error of asin(noise / H)', () => {
    // 1 µT across a 20 µT horizontal field: asin(0.05) = 2.866°.
    expect(whiteHeadingNoiseRad(1, 20) / RAD).toBeCloseTo(2.866, 3);
    // No horizontal field (at a magnetic pole): the heading can be anything, at most 90°.
    expect(whiteHeadingNoiseRad(1, 0) / RAD).toBeCloseTo(90, 9);
  });

  it('white noise and a floor add in quadrature', () => {
    const white = 3 * RAD;
    expect(headingSigmaRad(white, 4, 0, 1) / RAD).toBeCloseTo(5, 9);
    expect(gateWidthRad(white, 4) / RAD).toBeCloseTo(5, 9);
  });

  it('an innovation is measured in σ of the predicted spread and the gate together', () => {
    // Predicted 3°, gate 4°: a 10° innovation is 2σ; sign does not matter.
    expect(innovationSigmas(-10 * RAD, (3 * RAD) ** 2, 4 * RAD)).toBeCloseTo(2, 9);
  });
});
