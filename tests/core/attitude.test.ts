/**
 * Gyroscope fusion on physical scenarios with known answers: a phone turning at a known rate
 * with a 10 Hz magnetometer (Chrome's), a gyroscope with a bias, and the fallback without one.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { createAttitude, gyroUpdate, noteMagDirection } from '../../src/core/attitude';
import { attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../helpers/scenario';

const FIELD = worldField(0, 60, 48);
const rad = (d: number) => (d * Math.PI) / 180;

/** A flat phone turning clockwise at `rateDegS` from heading 0, mag at 10 Hz, acc and gyro at 60 Hz. */
function turning(e: CompassEngine, opts: { rateDegS: number; seconds: number; gyroBiasRadS?: number; gyro: boolean; noiseUt?: number }) {
  const r = rng(5);
  const errsBetween: number[] = [];
  for (let k = 0; k <= opts.seconds * 60; k++) {
    const tMs = 1000 + (k * 1000) / 60;
    const yaw = (opts.rateDegS * (tMs - 1000)) / 1000;
    const att = attitude(yaw, 3, -2);
    const { mag, acc } = readings(att, FIELD);
    e.accelerometer(tMs, acc[0], acc[1], acc[2]);
    // Turning clockwise seen from above is a rate of −ω about the world's up; in the (slightly
    // tilted) device frame that is Rᵀ·(0, 0, −ω).
    const w = -rad(opts.rateDegS);
    if (opts.gyro) e.gyroscope(tMs, att[6] * w, att[7] * w, att[8] * w + (opts.gyroBiasRadS ?? 0));
    if (k % 6 === 0) {
      const n = opts.noiseUt ?? 0;
      e.magnetometer(tMs, mag[0] + n * r.normal(), mag[1] + n * r.normal(), mag[2] + n * r.normal());
    } else if (e.state.magneticHeadingDeg !== null && tMs > 4000) {
      // Between magnetometer readings: does the heading keep up?
      errsBetween.push(headingError(e.state.magneticHeadingDeg, trueHeadingOf(att, referenceDevice('screen-up', 0))!));
    }
  }
  return errsBetween;
}

describe('gyroscope fusion', () => {
  it('turning at 60°/s with a 10 Hz magnetometer: with the gyroscope the heading moves between readings and keeps up', () => {
    const fused = new CompassEngine({ backgroundCalibration: false });
    const errs = turning(fused, { rateDegS: 60, seconds: 8, gyro: true });
    expect(fused.state.fused).toBe(true);
    const worst = Math.max(...errs);
    // Without it the needle steps by 6° per magnetometer reading and lags behind the filter.
    const plain = new CompassEngine({ backgroundCalibration: false });
    const errsPlain = turning(plain, { rateDegS: 60, seconds: 8, gyro: false });
    expect(plain.state.fused).toBe(false);
    const worstPlain = Math.max(...errsPlain);
    console.log(`turning at 60°/s: worst error between magnetometer readings ${worst.toFixed(2)}° fused, ${worstPlain.toFixed(2)}° without the gyroscope`);
    expect(worst).toBeLessThan(0.5);
    expect(worstPlain).toBeGreaterThan(3);
  });

  it('learns a gyroscope bias while the phone is still (gyroscope, accelerometer and field all steady)', () => {
    const s = createAttitude();
    const bias = [0.006, -0.01, 0.008]; // 0.8°/s in all
    for (let k = 0; k < 6000; k++) {
      if (k % 5 === 0) noteMagDirection(s, k * 10, 10, 20, -40);
      gyroUpdate(s, k * 10, bias[0], bias[1], bias[2]);
    }
    for (let i = 0; i < 3; i++) expect(s.biasRadS[i]).toBeCloseTo(bias[i], 4);
  });

  it('does not mistake a slow turn for a bias: the field moves, so nothing is learned', () => {
    const s = createAttitude();
    for (let k = 0; k < 6000; k++) {
      const a = (k * 10 / 1000) * 0.03; // 1.7°/s about the vertical
      if (k % 5 === 0) noteMagDirection(s, k * 10, 20 * Math.sin(a), 20 * Math.cos(a), -40);
      gyroUpdate(s, k * 10, 0, 0, -0.03);
    }
    expect(Math.hypot(s.biasRadS[0], s.biasRadS[1], s.biasRadS[2])).toBeLessThan(0.003);
  });

  it('a biased gyroscope does not pull the heading away while still: the magnetometer holds it', () => {
    const e = new CompassEngine({ backgroundCalibration: false });
    turning(e, { rateDegS: 0, seconds: 30, gyro: true, gyroBiasRadS: rad(0.8), noiseUt: 0.4 });
    expect(headingError(e.state.magneticHeadingDeg!, 0)).toBeLessThan(0.5);
  });

  it('when the gyroscope stops, the compass falls back to the accelerometer and magnetometer', () => {
    const e = new CompassEngine({ backgroundCalibration: false });
    turning(e, { rateDegS: 20, seconds: 3, gyro: true });
    expect(e.state.fused).toBe(true);
    const att = attitude(123, 0, 0);
    const { mag, acc } = readings(att, FIELD);
    for (let t = 10_000; t < 14_000; t += 20) { e.accelerometer(t, acc[0], acc[1], acc[2]); e.magnetometer(t, mag[0] + ((t / 20) % 2) * 0.01, mag[1], mag[2]); }
    expect(e.state.fused).toBe(false);
    expect(headingError(e.state.magneticHeadingDeg!, 123)).toBeLessThan(0.1);
  });
});
