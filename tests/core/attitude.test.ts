/**
 * Gyroscope fusion on physical scenarios with known answers: a phone turning at a known rate
 * with a 10 Hz magnetometer (Chrome's), walks that never stop with a residual gyroscope bias, a
 * start from a bent field, and the fallback without a gyroscope.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { feedWalk, makeWalk, walkDefaults } from '../../src/sim/walk';
import { attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../../src/sim/scenario';

const FIELD = worldField(0, 60, 48);

/** The engine's learned gyroscope bias, rad/s (its fusion state, read for the test). */
function biasOf(e: CompassEngine): Readonly<Float64Array> {
  return e.gyroBiasRadS;
}

/** A device-frame disturbance that turns the horizontal field by about `deg` (a bent field). */
function bendOf(r: number[], deg: number): [number, number, number] {
  // The field's horizontal part turned by deg, minus the field: in the world, then into the device.
  const f = worldField(walkDefaults.declinationDeg, walkDefaults.inclinationDeg, walkDefaults.fieldUt);
  const c = Math.cos(rad(deg)),
    s = Math.sin(rad(deg));
  const turned = [f[0] * c + f[1] * s, -f[0] * s + f[1] * c, f[2]];
  const d = [turned[0] - f[0], turned[1] - f[1], 0];
  return [r[0] * d[0] + r[3] * d[1] + r[6] * d[2], r[1] * d[0] + r[4] * d[1] + r[7] * d[2], r[2] * d[0] + r[5] * d[1] + r[8] * d[2]];
}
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

  it('learns a residual gyroscope bias of 0.5°/s and 2°/s while the phone is walked and never still, and the heading stays right', () => {
    for (const degS of [0.5, 2]) {
      const b = rad(degS);
      const bias: [number, number, number] = [b, -b, b];
      const walk = makeWalk({ ...walkDefaults, seed: 7, seconds: 90, gyroBiasRadS: bias });
      const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up' });
      e.setManualDeclination(walkDefaults.declinationDeg);
      const errs: number[] = [];
      feedWalk(walk, e, (t) => {
        if (t > 60_000) errs.push(headingError(e.state.headingDeg, walk.truthAt(t)));
      });
      const learned = Array.from(biasOf(e));
      const worst = Math.max(...errs);
      console.log(
        `walking with a ${degS}°/s bias: learned (${learned.map((x) => (x / rad(1)).toFixed(2)).join(', ')}) °/s; worst heading error in the last 30 s ${worst.toFixed(2)}°`,
      );
      // Within a tenth of the bias (plus the 0.03°/s a noisy minute leaves): the rest is taken up by the field's corrections.
      for (let i = 0; i < 3; i++) expect(Math.abs(learned[i] - bias[i])).toBeLessThan(0.1 * Math.abs(bias[i]) + rad(0.03));
      expect(worst).toBeLessThan(2);
    }
  });

  it('does not mistake a start-up correction for a bias: a heading that starts 40° off (a bent first field) is put right, and the unbiased gyroscope stays unbiased', () => {
    const walk = makeWalk({ ...walkDefaults, seed: 3, seconds: 40, disturbanceUt: (tS, r) => (tS < 2 ? bendOf(r, 40) : [0, 0, 0]) });
    const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up' });
    e.setManualDeclination(walkDefaults.declinationDeg);
    const late: number[] = [];
    feedWalk(walk, e, (t) => {
      if (t > 20_000) late.push(headingError(e.state.headingDeg, walk.truthAt(t)));
    });
    const learned = Array.from(biasOf(e));
    console.log(
      `start 40° off: learned bias (${learned.map((x) => (x / rad(1)).toFixed(2)).join(', ')}) °/s, worst error after 20 s ${Math.max(...late).toFixed(2)}°`,
    );
    for (const x of learned) expect(Math.abs(x)).toBeLessThan(rad(0.1));
    expect(Math.max(...late)).toBeLessThan(1.5);
  });

  it('rides through 40 s of a distrusted field on a gyroscope with a 0.3°/s bias: the ± grows as it goes and covers the error, then the field takes over again', () => {
    const b = rad(0.3);
    // A steel beam overhead for 40 s of the walk: half as much field again, and bent 30° across.
    const beam = (tS: number, r: number[]): [number, number, number] => {
      if (tS < 40 || tS >= 80) return [0, 0, 0];
      const bend = bendOf(r, 30),
        f = walkDefaults.fieldUt * 0.5;
      return [bend[0] + r[6] * -f, bend[1] + r[7] * -f, bend[2] + r[8] * -f];
    };
    const walk = makeWalk({ ...walkDefaults, seed: 11, seconds: 100, gyroBiasRadS: [b, b, -b], disturbanceUt: beam });
    const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up' });
    e.setManualDeclination(walkDefaults.declinationDeg);
    const during: Array<{ tS: number; err: number; acc: number; disturbed: boolean }> = [];
    const after: number[] = [];
    feedWalk(walk, e, (t) => {
      const err = headingError(e.state.headingDeg, walk.truthAt(t)),
        tS = (t - 1000) / 1000;
      if (tS >= 41 && tS < 80) during.push({ tS, err, acc: e.state.accuracyDeg ?? 0, disturbed: e.state.disturbed });
      if (tS >= 86) after.push(err);
    });
    const early = during.filter((x) => x.tS < 45),
      late = during.filter((x) => x.tS > 75);
    const mean = (xs: number[]) => xs.reduce((a, x) => a + x, 0) / xs.length;
    console.log(
      `ride-through: ± ${mean(early.map((x) => x.acc)).toFixed(1)}° at its start, ${mean(late.map((x) => x.acc)).toFixed(1)}° at its end; worst error ${Math.max(...during.map((x) => x.err)).toFixed(2)}°; worst after ${Math.max(...after).toFixed(2)}°`,
    );
    expect(during.every((x) => x.disturbed)).toBe(true);
    expect(mean(late.map((x) => x.acc))).toBeGreaterThan(mean(early.map((x) => x.acc)));
    expect(during.filter((x) => x.err <= x.acc).length / during.length).toBeGreaterThan(0.9);
    expect(Math.max(...after)).toBeLessThan(2);
  });

  it('a steel beam that stays inside the strength and dip gates (30% more field, bent 30°) is kept out by the innovation alone for at least 15 s', () => {
    const b = rad(0.3);
    const beam = (tS: number, r: number[]): [number, number, number] => {
      if (tS < 40 || tS >= 80) return [0, 0, 0];
      const bend = bendOf(r, 30),
        f = walkDefaults.fieldUt * 0.3;
      return [bend[0] + r[6] * -f, bend[1] + r[7] * -f, bend[2] + r[8] * -f];
    };
    const walk = makeWalk({ ...walkDefaults, seed: 11, seconds: 100, gyroBiasRadS: [b, b, -b], disturbanceUt: beam });
    const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up' });
    e.setManualDeclination(walkDefaults.declinationDeg);
    let letInS = Infinity;
    let worst = 0;
    feedWalk(walk, e, (t) => {
      const tS = (t - 1000) / 1000;
      if (tS < 41 || tS >= 80 || letInS < Infinity) return;
      if (!e.state.disturbed) letInS = tS - 40;
      else worst = Math.max(worst, headingError(e.state.headingDeg, walk.truthAt(t)));
    });
    console.log(`in-gate beam: kept out for ${letInS === Infinity ? 'all 40' : letInS.toFixed(1)} s, worst error meanwhile ${worst.toFixed(2)}°`);
    // Once let in it is followed: the limit of what a gyroscope with a 0.3°/s bias can defend.
    expect(letInS).toBeGreaterThan(15);
    expect(worst).toBeLessThan(5);
  });

  it('does not mistake a slow turn for a bias: the gyroscope is right and nothing is learned', () => {
    const e = new CompassEngine({ backgroundCalibration: false });
    turning(e, { rateDegS: 1.7, seconds: 60, gyro: true, noiseUt: 0.4 });
    const b = biasOf(e);
    expect(Math.hypot(b[0], b[1], b[2])).toBeLessThan(rad(0.05));
  });

  it('a biased gyroscope (0.8°/s) does not pull the heading away while the phone lies still: stillness reads the bias', () => {
    const e = new CompassEngine({ backgroundCalibration: false });
    turning(e, { rateDegS: 0, seconds: 30, gyro: true, gyroBiasRadS: rad(0.8), noiseUt: 0.4 });
    expect(headingError(e.state.magneticHeadingDeg, 0)).toBeLessThan(0.5);
  });

  it('when the gyroscope stops, the compass falls back to the accelerometer and magnetometer', () => {
    const e = new CompassEngine({ backgroundCalibration: false });
    turning(e, { rateDegS: 20, seconds: 3, gyro: true });
    expect(e.state.fused).toBe(true);
    const att = attitude(123, 0, 0);
    const { mag, acc } = readings(att, FIELD);
    for (let t = 10_000; t < 14_000; t += 20) {
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      e.magnetometer(t, mag[0] + ((t / 20) % 2) * 0.01, mag[1], mag[2]);
    }
    expect(e.state.fused).toBe(false);
    expect(headingError(e.state.magneticHeadingDeg, 123)).toBeLessThan(0.1);
  });
});
