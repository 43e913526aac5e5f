/**
 * The physical floor (src/eval/oracle.ts): on a still hold with a known field and attitude, the
 * oracle's heading is the truth without noise, and with noise it averages down as 1/√n.
 */
import { describe, expect, it } from 'vitest';
import { oracleHeadings } from '../../src/eval/oracle';
import { G, attitude, headingError, rng, toDevice, trueHeadingOf, worldField } from '../../src/sim/scenario';

describe('the oracle', () => {
  const field = worldField(8, 70, 50);
  const R = attitude(123, 20, -15);
  const truth = trueHeadingOf(R, [0, 1, 0])!;
  const make = (sigmaUt: number, seed: number) => {
    const r = rng(seed);
    const m = toDevice(R, field),
      a = toDevice(R, [0, 0, G]);
    const mag = Array.from({ length: 100 }, (_, i) => ({
      tMs: 1000 + i * 100,
      mag: [m[0] + sigmaUt * r.normal(), m[1] + sigmaUt * r.normal(), m[2] + sigmaUt * r.normal()],
    }));
    const accelerometer = Array.from({ length: 600 }, (_, i) => [1000 + i * (1000 / 60), a[0], a[1], a[2]]);
    return oracleHeadings({ mag, accelerometer, windows: [{ startMs: 1000, endMs: 11_000 }], declinationDeg: 8 });
  };

  it('without noise it is the truth, at every reading of the hold', () => {
    for (const h of make(0, 1)) expect(headingError(h, truth)).toBeLessThan(1e-9);
  });

  it('with noise its error falls as more of the hold is averaged', () => {
    let early = 0,
      late = 0;
    for (let seed = 1; seed <= 30; seed++) {
      const o = make(0.4, seed);
      early += headingError(o[3], truth) ** 2;
      late += headingError(o[99], truth) ** 2;
    }
    // 4 readings against 100: about 5× less error (√25).
    expect(Math.sqrt(late / 30)).toBeLessThan(Math.sqrt(early / 30) / 3);
  });
});
