import { describe, expect, it } from 'vitest';
import { CLAMP_TO_1S, EVERY_STEP, RESTART_AFTER_1S, lowPassGain, restartAfter } from '../../src/core/low-pass';

/** Runs x += gain · (1 − x) from x = 0 in steps of `dtS` for `totalS` seconds: an RC filter's step response. */
function stepResponse(dtS: number, totalS: number, tauS: number): number {
  let x = 0;
  for (let t = 0; t < totalS - 1e-9; t += dtS) x += lowPassGain(dtS, tauS) * (1 - x);
  return x;
}

describe('lowPassGain', () => {
  it("follows an RC filter's step response, 1 − e^(−t/τ), whatever the sensor's rate", () => {
    for (const dtS of [0.005, 0.1, 0.5]) {
      expect(stepResponse(dtS, 2, 2)).toBeCloseTo(1 - Math.exp(-1), 12);
      expect(stepResponse(dtS, 6, 2)).toBeCloseTo(1 - Math.exp(-3), 12);
    }
  });

  it('a step of no time changes nothing, or restarts, as the rule says', () => {
    expect(lowPassGain(0, 1, EVERY_STEP)).toBe(0);
    expect(lowPassGain(-0.2, 1, EVERY_STEP)).toBe(0);
    expect(lowPassGain(0, 1, RESTART_AFTER_1S)).toBe(1);
    expect(lowPassGain(-5, 1, CLAMP_TO_1S)).toBe(0);
  });

  it('a gap starts the filter afresh from the reading; a step up to the gap is ordinary', () => {
    expect(lowPassGain(1, 3, RESTART_AFTER_1S)).toBe(1);
    expect(lowPassGain(7, 3, restartAfter(5))).toBe(1);
    expect(lowPassGain(0.999, 3, RESTART_AFTER_1S)).toBeCloseTo(1 - Math.exp(-0.999 / 3), 15);
    // The first reading of a stream comes an infinite time after none.
    expect(lowPassGain(Infinity, 3, RESTART_AFTER_1S)).toBe(1);
    expect(lowPassGain(Infinity, 3, EVERY_STEP)).toBe(1);
  });

  it('a clamped step counts as one second however long the pause', () => {
    expect(lowPassGain(30, 30, CLAMP_TO_1S)).toBeCloseTo(1 - Math.exp(-1 / 30), 15);
    expect(lowPassGain(Infinity, 30, CLAMP_TO_1S)).toBeCloseTo(1 - Math.exp(-1 / 30), 15);
    expect(lowPassGain(1, 30, CLAMP_TO_1S)).toBeCloseTo(1 - Math.exp(-1 / 30), 15);
  });

  it('is always a gain in [0, 1]', () => {
    for (const dtS of [-1, 0, 1e-6, 0.01, 1, 5, 1e9, Infinity]) {
      for (const rule of [undefined, EVERY_STEP, RESTART_AFTER_1S, CLAMP_TO_1S]) {
        const k = lowPassGain(dtS, 0.5, rule);
        if (rule === undefined && !(dtS >= 0)) continue;
        expect(k).toBeGreaterThanOrEqual(0);
        expect(k).toBeLessThanOrEqual(1);
      }
    }
  });
});
