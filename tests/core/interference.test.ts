/**
 * Interference on synthetic scenarios with known answers: a magnet brought close and left there
 * (a step), a magnet going by, and a slow drift; with and without the gyroscope. The truth is the
 * phone's attitude, which the disturbance does not change.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { createInterference, defaultInterferenceSettings, judgeInterference } from '../../src/core/interference';
import { nodeMagneticModel } from '../../src/cli/node-model';
import { attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../helpers/scenario';

const model = nodeMagneticModel();
const WHEN = Date.UTC(2026, 5, 1);
const HELSINKI = { lat: 60.17, lon: 24.94 };
const f = model.fieldAt(HELSINKI.lat, HELSINKI.lon, 0, WHEN);
const FIELD = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityNt / 1000);

interface Out { tS: number; err: number | null; disturbed: boolean; accuracy: number | null; heading: number | null }

/**
 * A phone held still at heading 70° (slowly swaying ±10° so the gyroscope has work), for 40 s;
 * `extraUt(t)` is added to the field in the device frame (the disturbance).
 */
function run(gyro: boolean, extraUt: (tS: number) => [number, number, number]): Out[] {
  const e = new CompassEngine({ backgroundCalibration: false }, model);
  e.position(HELSINKI.lat, HELSINKI.lon, 0, WHEN);
  const r = rng(3);
  const out: Out[] = [];
  const yawAt = (tS: number) => 70 + 10 * Math.sin((2 * Math.PI * tS) / 8);
  for (let k = 0; k <= 40 * 100; k++) {
    const tS = k / 100, tMs = 1000 + k * 10;
    const att = attitude(yawAt(tS), 4, -3);
    const { mag, acc } = readings(att, FIELD);
    e.accelerometer(tMs, acc[0] + 0.04 * r.normal(), acc[1] + 0.04 * r.normal(), acc[2] + 0.04 * r.normal());
    if (gyro) {
      const w = ((-2 * Math.PI * 10) / 8) * Math.cos((2 * Math.PI * tS) / 8) * (Math.PI / 180);
      e.gyroscope(tMs, att[6] * w, att[7] * w, att[8] * w);
    }
    if (k % 5 === 0) {
      const x = extraUt(tS);
      e.magnetometer(tMs, mag[0] + x[0] + 0.4 * r.normal(), mag[1] + x[1] + 0.4 * r.normal(), mag[2] + x[2] + 0.4 * r.normal());
      const truth = trueHeadingOf(att, referenceDevice('screen-up', 0))!;
      const s = e.state;
      out.push({ tS, err: s.headingDeg === null ? null : headingError(s.headingDeg, truth), disturbed: s.disturbed, accuracy: s.accuracyDeg, heading: s.headingDeg });
    }
  }
  return out;
}

const during = (o: Out[], a: number, b: number) => o.filter((x) => x.tS >= a && x.tS < b);
const worst = (o: Out[]) => Math.max(...o.map((x) => x.err ?? 180));
const ZERO: [number, number, number] = [0, 0, 0];

describe('interference', () => {
  it('clean: never flagged, and the stated accuracy covers the error', () => {
    for (const gyro of [true, false]) {
      const o = during(run(gyro, () => ZERO), 3, 40);
      expect(o.filter((x) => x.disturbed).length).toBe(0);
      expect(o.filter((x) => x.err! <= x.accuracy!).length / o.length).toBeGreaterThan(0.68);
    }
  });

  it('a magnet brought close and left there (a 30 µT step at 10-25 s): flagged at once, the heading held, back without a jump', () => {
    const magnet = (tS: number): [number, number, number] => (tS >= 10 && tS < 25 ? [30, -15, -25] : ZERO);
    for (const gyro of [true, false]) {
      const o = run(gyro, magnet);
      const d = during(o, 10, 25);
      expect(d[0].disturbed).toBe(true);
      expect(d.every((x) => x.disturbed)).toBe(true);
      // With the gyroscope the swaying phone is followed through it; without, the heading is held,
      // so the sway (±10°) shows as error, and the stated accuracy must say so.
      if (gyro) expect(worst(d)).toBeLessThan(2);
      else expect(d.filter((x) => x.err! <= x.accuracy!).length / d.length).toBeGreaterThan(0.9);
      // The stated accuracy widens while the field is distrusted.
      const cleanAcc = during(o, 3, 10).reduce((a, x) => a + x.accuracy!, 0) / during(o, 3, 10).length;
      expect(Math.min(...d.map((x) => x.accuracy!))).toBeGreaterThan(cleanAcc + 2);
      // Cleared within a couple of seconds of the magnet going, and no jump on the way back.
      const after = during(o, 27, 40);
      expect(after.every((x) => !x.disturbed)).toBe(true);
      // No jump on the way back: no worse than the same phone with no magnet at all.
      expect(worst(during(o, 27, 40))).toBeLessThan(worst(during(run(gyro, () => ZERO), 27, 40)) + 1);
      console.log(`magnet step, ${gyro ? 'gyroscope' : 'no gyroscope'}: worst error during ${worst(d).toFixed(2)}°, after ${worst(during(o, 25, 40)).toFixed(2)}°`);
    }
  });

  it('a magnet there from the start (the app opened beside it), then taken away: trusted again within two seconds, its doubt gone (with a gyroscope) or fading', () => {
    // The first readings are disturbed, so they say nothing about the Earth's field; the clean
    // field that follows is not a "sudden change" from them.
    const magnet = (tS: number): [number, number, number] => (tS < 3 ? [30, -15, -25] : ZERO);
    for (const gyro of [true, false]) {
      const o = run(gyro, magnet);
      expect(during(o, 0, 3).every((x) => x.disturbed)).toBe(true);
      expect(during(o, 5, 40).every((x) => !x.disturbed)).toBe(true);
      const clean = during(run(gyro, () => ZERO), 8, 40);
      expect(worst(during(o, 8, 40))).toBeLessThan(worst(clean) + 1);
      // And says so. With a gyroscope the heading is set from the first clean field and the
      // accuracy is back at once to what the same phone states with no magnet. Without one the
      // field just after a disturbance may still be bent, so the doubt fades over seconds (and
      // covers the error meanwhile), not ±180° for ever.
      const cleanAcc = Math.max(...clean.map((x) => x.accuracy!)) + 1;
      const back = during(o, gyro ? 6 : 25, 40);
      expect(Math.max(...back.map((x) => x.accuracy!))).toBeLessThan(cleanAcc);
      expect(during(o, 4, 40).every((x) => x.err! <= x.accuracy!)).toBe(true);
    }
  });

  it('a magnet going by (1 s, 15 µT at its closest): flagged by the sudden change; the heading does not follow it', () => {
    const passing = (tS: number): [number, number, number] => {
      // Passing under the phone: mostly along the vertical, which the strength shows.
      const a = Math.exp(-(((tS - 20) / 0.35) ** 2)) * 15;
      return [a * 0.3, a * 0.2, -a];
    };
    const o = run(true, passing);
    expect(during(o, 19.8, 20.2).some((x) => x.disturbed)).toBe(true);
    expect(worst(during(o, 18, 30))).toBeLessThan(1.5);
    const plain = run(false, passing);
    expect(during(plain, 19.8, 20.2).some((x) => x.disturbed)).toBe(true);
  });

  it('a slow drift (a hard iron creeping 1 µT/s for 30 s): the accuracy widens as the field departs, and it is flagged once past the gate', () => {
    const drift = (tS: number): [number, number, number] => (tS < 5 ? ZERO : [0.3 * Math.min(30, tS - 5), 0, -Math.min(30, tS - 5)]);
    const o = run(true, drift);
    const acc = (a: number, b: number) => during(o, a, b).reduce((s, x) => s + x.accuracy!, 0) / during(o, a, b).length;
    expect(acc(12, 14)).toBeGreaterThan(acc(3, 5));
    expect(o.at(-1)!.disturbed).toBe(true);
    // Honest throughout: the error stays inside the stated accuracy.
    const d = during(o, 3, 40);
    expect(d.filter((x) => x.err! <= x.accuracy!).length / d.length).toBeGreaterThan(0.9);
  });
});

describe('the innovation gate on its own', () => {
  it('a heading about one gate off (noise carrying the disagreement back and forth across 15°) is still realigned after the wait', () => {
    // Clean strength and dip, a gyroscope, a heading that has agreed with the field before (so
    // it is defended for 5 s) and now disagrees by 15° ± 2° at 10 Hz.
    const s = createInterference();
    const expectedUt = 50, dip = 70;
    let t = 0;
    for (; t < 2000; t += 100) judgeInterference(s, t, expectedUt, dip, expectedUt, dip, true, 0.5);
    expect(s.agreedOnce).toBe(true);
    let realignedAtMs = Infinity;
    const r = rng(4);
    for (const start = t; t < start + 15_000; t += 100) {
      judgeInterference(s, t, expectedUt, dip, expectedUt, dip, true, 15 + 2 * (2 * r.uniform() - 1));
      if (s.realigning) { realignedAtMs = t - start; break; }
    }
    expect(realignedAtMs).toBeGreaterThanOrEqual(defaultInterferenceSettings.realignAfterS * 1000);
    expect(realignedAtMs).toBeLessThan(defaultInterferenceSettings.realignAfterS * 1000 + 1000);
  });
});
