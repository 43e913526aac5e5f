/** norm3 (src/core/norm3.ts) against Math.hypot, the builtin it stands in for on every reading: the same double, bit for bit. */
import { describe, expect, it } from 'vitest';
import { norm3 } from '../../src/core/norm3';

/** A seeded generator (mulberry32). */
function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

describe('norm3', () => {
  it("is Math.hypot's double for a million 3-vectors of sensor sizes and far beyond (1e-300 to 1e300, either sign, parts of very different sizes)", () => {
    const u = rng(3);
    const part = () => (u() < 0.5 ? -1 : 1) * u() * 10 ** (u() < 0.9 ? u() * 6 - 3 : u() * 600 - 300);
    const bad: string[] = [];
    for (let i = 0; i < 1_000_000; i++) {
      const x = part(),
        y = part(),
        z = part();
      if (!Object.is(norm3(x, y, z), Math.hypot(x, y, z)) && bad.length < 5) bad.push(`${x}, ${y}, ${z}: ${norm3(x, y, z)}, not ${Math.hypot(x, y, z)}`);
    }
    expect(bad).toEqual([]);
  });

  it('zeros (negative too), infinities (even beside NaN), NaN, the largest and smallest doubles: as Math.hypot', () => {
    const specials = [0, -0, 1, -1, Infinity, -Infinity, NaN, Number.MAX_VALUE, -Number.MAX_VALUE, Number.MIN_VALUE, 1e308, 9.81];
    for (const x of specials)
      for (const y of specials) for (const z of specials) expect(Object.is(norm3(x, y, z), Math.hypot(x, y, z)), `${x}, ${y}, ${z}`).toBe(true);
  });
});
