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
    for (let t = 100; t <= 5000; t += 100) { out = updateHeadingFilter(f, t, 10); seen.push(out); }
    // Never swings back through 180°: every output stays within the 20° arc from 350 to 10.
    for (const h of seen) expect(headingError(h, 0)).toBeLessThanOrEqual(10 + 1e-9);
    expect(headingError(out, 10)).toBeLessThan(0.5);
  });

  it('stays in [0, 360) and never returns NaN on bad input', () => {
    const f = createHeadingFilter({ kind });
    updateHeadingFilter(f, 0, 359.9);
    for (const [t, h] of [[10, NaN], [20, Infinity], [NaN, 5], [30, -0.0001], [40, 720.5]] as const) {
      const out = updateHeadingFilter(f, t, h);
      expect(out).toBeGreaterThanOrEqual(0);
      expect(out).toBeLessThan(360);
    }
  });

  it('works on time, not sample count: the same motion at 10 Hz and 50 Hz settles alike', () => {
    // A 90° turn in 0.5 s (a hand's quick turn), then still; settling counted from the turn's end.
    const at = (t: number) => (t < 2000 ? 0 : t < 2500 ? 90 * (1 - Math.cos((Math.PI * (t - 2000)) / 500)) / 2 : 90);
    const settle = (hz: number) => {
      const f = createHeadingFilter({ kind });
      const dt = 1000 / hz;
      for (let t = 0; t < 2500; t += dt) updateHeadingFilter(f, t, at(t));
      for (let t = 2500; t < 10000; t += dt) {
        if (headingError(updateHeadingFilter(f, t, at(t)), 90) < 2) return t - 2500;
      }
      return Infinity;
    };
    const a = settle(10), b = settle(50);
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
