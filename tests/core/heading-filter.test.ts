import { describe, expect, it } from 'vitest';
import { createHeadingFilter, updateHeadingFilter, type HeadingFilterKind } from '../../src/core/heading-filter';
import { headingError, rng } from '../../src/sim/scenario';

const KINDS: HeadingFilterKind[] = ['an4248', 'adaptive'];

describe.each(KINDS)('%s heading filter', (kind) => {
  it('crosses the 0/360 seam the short way', () => {
    const f = createHeadingFilter({ kind });
    updateHeadingFilter(f, 0, 350);
    let out = 0;
    const seen: number[] = [];
    for (let t = 100; t <= 5000; t += 100) {
      out = updateHeadingFilter(f, t, 10);
      seen.push(out);
    }
    // Never swings back through 180°: every output stays within the 20° arc from 350 to 10.
    for (const h of seen) expect(headingError(h, 0)).toBeLessThanOrEqual(10 + 1e-9);
    expect(headingError(out, 10)).toBeLessThan(0.5);
  });

  it('stays in [0, 360) and never returns NaN on bad input', () => {
    const f = createHeadingFilter({ kind });
    updateHeadingFilter(f, 0, 359.9);
    for (const [t, h] of [
      [10, NaN],
      [20, Infinity],
      [NaN, 5],
      [30, -0.0001],
      [40, 720.5],
    ] as const) {
      const out = updateHeadingFilter(f, t, h);
      expect(out).toBeGreaterThanOrEqual(0);
      expect(out).toBeLessThan(360);
    }
  });

  it('works on time, not sample count: the same motion at 10 Hz and 50 Hz settles alike', () => {
    // A 90° turn in 0.5 s (a hand's quick turn), then still; settling counted from the turn's end.
    const at = (t: number) => (t < 2000 ? 0 : t < 2500 ? (90 * (1 - Math.cos((Math.PI * (t - 2000)) / 500))) / 2 : 90);
    const settle = (hz: number) => {
      const f = createHeadingFilter({ kind });
      const dt = 1000 / hz;
      for (let t = 0; t < 2500; t += dt) updateHeadingFilter(f, t, at(t));
      for (let t = 2500; t < 10000; t += dt) {
        if (headingError(updateHeadingFilter(f, t, at(t)), 90) < 2) return t - 2500;
      }
      return Infinity;
    };
    const a = settle(10),
      b = settle(50);
    expect(a).toBeLessThan(3000);
    expect(Math.abs(a - b)).toBeLessThanOrEqual(150);
  });

  it('after a tumble (headings jumping all over for 30 s), a still phone is followed within a second', () => {
    const f = createHeadingFilter({ kind });
    let t = 0;
    for (let k = 0; k < 300; k++, t += 100) updateHeadingFilter(f, t, (k * 137.5) % 360);
    let settledAt = Infinity;
    for (let k = 0; k < 100; k++, t += 100) {
      if (headingError(updateHeadingFilter(f, t, 10), 10) < 1 && settledAt === Infinity) settledAt = k * 100;
    }
    console.log(kind, 'settled after the tumble in', settledAt, 'ms');
    expect(settledAt).toBeLessThanOrEqual(kind === 'an4248' ? 3000 : 1000);
  });

  it('restarts at the new reading after a long gap instead of gliding', () => {
    const f = createHeadingFilter({ kind });
    updateHeadingFilter(f, 0, 0);
    updateHeadingFilter(f, 100, 0);
    expect(updateHeadingFilter(f, 10_000, 120)).toBeCloseTo(120, 9);
  });
});

describe('adaptive filter versus AN4248 on noise', () => {
  it('is steadier at rest and still settles after a 90° turn quickly', () => {
    const measure = (kind: HeadingFilterKind) => {
      const f = createHeadingFilter({ kind });
      const r = rng(7);
      const errs: number[] = [];
      let settleMs = Infinity;
      for (let t = 0; t < 20000; t += 100) {
        const truth = t < 10000 ? 45 : 135;
        const out = updateHeadingFilter(f, t, truth + 1.5 * r.normal());
        if (t >= 5000 && t < 10000) errs.push(headingError(out, truth));
        if (t >= 10000 && settleMs === Infinity && headingError(out, truth) < 2) settleMs = t - 10000;
      }
      return { jitter: Math.sqrt(errs.reduce((s, e) => s + e * e, 0) / errs.length), settleMs };
    };
    const an = measure('an4248');
    const ad = measure('adaptive');
    expect(ad.jitter).toBeLessThan(an.jitter / 2);
    expect(ad.settleMs).toBeLessThanOrEqual(an.settleMs + 200);
  });
});

describe('adaptive filter: restarting cleanly (issue #13)', () => {
  const still = (f: ReturnType<typeof createHeadingFilter>, from: number, to: number, heading: number, sigma: number, r: ReturnType<typeof rng>) => {
    let out = 0;
    for (let t = from; t < to; t += 100) out = updateHeadingFilter(f, t, heading + sigma * r.normal());
    return out;
  };

  it('one reading weighs as one reading: the first after a second-long pause (a held stretch) does not inflate the noise it has learned', () => {
    const f = createHeadingFilter();
    const r = rng(21);
    still(f, 0, 10_000, 100, 1, r);
    const before = Math.sqrt(f.noiseVarDeg2);
    // The engine held the heading for 1.1 s; the next reading is 4° off (a 4σ one).
    updateHeadingFilter(f, 11_100, 104);
    still(f, 11_200, 12_000, 100, 1, r);
    const after = Math.sqrt(f.noiseVarDeg2);
    console.log(`noise learned ${before.toFixed(2)}° before the pause, ${after.toFixed(2)}° after it`);
    expect(after).toBeLessThan(1.3 * before);
  });

  it('a rate built while readings jumped does not carry over a pause: no overshoot when they resume', () => {
    const f = createHeadingFilter();
    // Readings racing round at 120°/s (gravity catching up with a tumble), then a pause, then still at 200°.
    for (let t = 0; t < 3000; t += 100) updateHeadingFilter(f, t, (t / 1000) * 120);
    let worst = 0;
    for (let t = 4000; t < 7000; t += 100) worst = Math.max(worst, headingError(updateHeadingFilter(f, t, 200), 200));
    expect(worst).toBeLessThan(0.5);
  });

  it('while the host says gravity is still settling on a new pose, it follows rather than averages', () => {
    const f = createHeadingFilter();
    const r = rng(22);
    still(f, 0, 10_000, 50, 2, r);
    // A small step (inside the motion gate) while the tilt is settling: followed at once.
    let out = 0;
    for (let t = 10_000; t < 10_300; t += 100) out = updateHeadingFilter(f, t, 54, true);
    expect(headingError(out, 54)).toBeLessThan(0.5);
  });

  it('a turn at 10 Hz in noise is followed to its end, and overshoot is not followed', () => {
    const f = createHeadingFilter();
    const r = rng(23);
    still(f, 0, 10_000, 0, 2, r);
    // 60°/s for 1 s, then still at 60°.
    let worstAfter = 0;
    for (let t = 10_000; t <= 11_000; t += 100) updateHeadingFilter(f, t, ((t - 10_000) / 1000) * 60 + 2 * r.normal());
    for (let t = 11_100; t < 14_000; t += 100) {
      const out = updateHeadingFilter(f, t, 60 + 2 * r.normal());
      if (t >= 12_500) worstAfter = Math.max(worstAfter, headingError(out, 60));
    }
    console.log(`after a 60°/s turn at 10 Hz with 2° of noise: worst ${worstAfter.toFixed(2)}° from 1.5 s on`);
    expect(worstAfter).toBeLessThan(2);
  });
});

describe('adaptive filter: a turn in heavy noise (78°N at 10 Hz)', () => {
  it('is followed to its end while its rate stands out of the noise, so the hold after it starts from where the turn ended', () => {
    // 5° per reading (7 µT of horizontal field, 0.4 µT of noise), a 100° turn in 1 s, 20 runs.
    let sum2 = 0,
      n = 0;
    const ease = (u: number) => 0.5 - 0.5 * Math.cos(Math.PI * u);
    for (let seed = 1; seed <= 20; seed++) {
      const f = createHeadingFilter();
      const r = rng(seed);
      for (let t = 0; t < 10_000; t += 100) updateHeadingFilter(f, t, 5 * r.normal());
      for (let t = 10_000; t <= 11_000; t += 100) updateHeadingFilter(f, t, 100 * ease((t - 10_000) / 1000) + 5 * r.normal());
      for (let t = 11_100; t < 15_000; t += 100) {
        const e = headingError(updateHeadingFilter(f, t, 100 + 5 * r.normal()), 100);
        if (t >= 12_500) {
          sum2 += e * e;
          n++;
        }
      }
    }
    const rms = Math.sqrt(sum2 / n);
    // Averaging 15–40 readings of 5° gives 0.8–1.3°: the floor is about 1°.
    console.log(`settled RMS after a turn in 5° of noise at 10 Hz: ${rms.toFixed(2)}°`);
    expect(rms).toBeLessThan(1.1);
  });
});

describe('adaptive filter: a scatter no still phone has is motion (issue #23)', () => {
  // At 10 Hz, 20 s of headings scattering 20° per reading (a phone swung in a running hand: the
  // tilt compass's error there), then the walker turns 40°. The truth is the step.
  const swung = (restNoiseLimitDeg: number) => {
    const f = createHeadingFilter();
    const r = rng(31);
    const errs: number[] = [];
    for (let t = 0; t < 24_000; t += 100) {
      const truth = t < 20_000 ? 10 : 50;
      const out = updateHeadingFilter(f, t, truth + 20 * r.normal(), false, restNoiseLimitDeg);
      if (t >= 20_500 && t < 22_500) errs.push(headingError(out, truth));
    }
    return errs.reduce((a, b) => a + b, 0) / errs.length;
  };

  it('beyond the limit the mean stays short: a 40° turn amid 20° of scatter is followed within half a second', () => {
    const limited = swung(4.3); // 1.5 µT across a 20 µT horizontal field
    const unlimited = swung(Infinity);
    console.log(`40° turn in 20° of scatter at 10 Hz, mean error 0.5-2.5 s after it: ${limited.toFixed(1)}° with the limit, ${unlimited.toFixed(1)}° without`);
    // Light smoothing of 20° of scatter leaves about 12° of error; the 4 s mean of a still phone lags the turn.
    expect(limited).toBeLessThan(14);
    expect(unlimited).toBeGreaterThan(20);
  });

  it("within the limit nothing changes: a still phone's 1.1° of noise and a turn give the same headings with or without it", () => {
    const run = (limit: number) => {
      const f = createHeadingFilter();
      const r = rng(32);
      const out: number[] = [];
      for (let t = 0; t < 30_000; t += 100) out.push(updateHeadingFilter(f, t, (t < 15_000 ? 200 : 290) + 1.1 * r.normal(), false, limit));
      return out;
    };
    expect(run(4.3)).toEqual(run(Infinity));
  });
});
