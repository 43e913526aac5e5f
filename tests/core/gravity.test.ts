/**
 * Gravity from the accelerometer: the plain low-pass, and the pose estimate the tilt compass
 * uses, which follows a new pose instead of averaging it in (issue #13: 0.4 s after a jump the
 * low-pass is still converging, and at high dip that lag times tan(dip) is a heading error).
 */
import { describe, expect, it } from 'vitest';
import { createGravity, gravitySettling, updateGravity } from '../../src/core/gravity';
import { G, attitude, rng, toDevice } from '../../src/sim/scenario';

const angleDeg = (a: ArrayLike<number>, b: ArrayLike<number>) => {
  const d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (Math.hypot(a[0], a[1], a[2]) * Math.hypot(b[0], b[1], b[2]));
  return (Math.acos(Math.max(-1, Math.min(1, d))) * 180) / Math.PI;
};

describe('gravity', () => {
  it('the pose estimate follows a 40° turn of the phone within a tenth of a second; the plain low-pass lags; then both agree', () => {
    const s = createGravity();
    const r = rng(5);
    const from = toDevice(attitude(0, 5, 0), [0, 0, G]),
      to = toDevice(attitude(0, 45, 0), [0, 0, G]);
    let t = 0;
    for (; t < 2000; t += 16) updateGravity(s, t, from[0] + 0.04 * r.normal(), from[1] + 0.04 * r.normal(), from[2] + 0.04 * r.normal());
    // The turn takes 0.3 s (|a| stays g: a rotation, not a shake).
    for (; t < 2300; t += 16) {
      const u = (t - 2000) / 300,
        a = toDevice(attitude(0, 5 + 40 * u, 0), [0, 0, G]);
      updateGravity(s, t, a[0], a[1], a[2]);
    }
    for (; t < 2400; t += 16) updateGravity(s, t, to[0] + 0.04 * r.normal(), to[1] + 0.04 * r.normal(), to[2] + 0.04 * r.normal());
    expect(gravitySettling(s, t)).toBe(true);
    console.log(`0.1 s after the turn: pose ${angleDeg(s.pose, to).toFixed(2)}° off, plain ${angleDeg(s.g, to).toFixed(2)}° off`);
    expect(angleDeg(s.pose, to)).toBeLessThan(1);
    expect(angleDeg(s.g, to)).toBeGreaterThan(5);
    for (; t < 3500; t += 16) updateGravity(s, t, to[0] + 0.04 * r.normal(), to[1] + 0.04 * r.normal(), to[2] + 0.04 * r.normal());
    expect(gravitySettling(s, t)).toBe(false);
    expect(angleDeg(s.pose, to)).toBeLessThan(0.3);
    expect(angleDeg(s.g, to)).toBeLessThan(0.3);
  });

  it("shaking (|a| away from g) is averaged, not followed: a walker's bounce does not move the pose", () => {
    const s = createGravity();
    const up = toDevice(attitude(30, 10, -5), [0, 0, G]);
    let worst = 0,
      worstPlain = 0;
    for (let t = 0; t < 5000; t += 10) {
      // A step's bounce: 2 m/s² up and down at 1.8 Hz, with a 1.5 m/s² sway across.
      const b = 2 * Math.sin((2 * Math.PI * 1.8 * t) / 1000),
        w = 1.5 * Math.cos((2 * Math.PI * 1.8 * t) / 1000);
      updateGravity(s, t, up[0] + w, up[1], up[2] + b);
      if (t > 1000) {
        worst = Math.max(worst, angleDeg(s.pose, up));
        worstPlain = Math.max(worstPlain, angleDeg(s.g, up));
      }
    }
    console.log(`bounce: pose ${worst.toFixed(2)}°, plain ${worstPlain.toFixed(2)}°`);
    // No more than the plain low-pass lets through.
    expect(worst).toBeLessThanOrEqual(worstPlain + 0.2);
  });
});
