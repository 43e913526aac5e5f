/**
 * Interference on synthetic scenarios with known answers: a magnet brought close and left there
 * (a step), a magnet going by, and a slow drift; with and without the gyroscope. The truth is the
 * phone's attitude, which the disturbance does not change.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { defaultTiltCompassSettings } from '../../src/core/paths/tilt-compass';
import { createFieldReading, createInterference, defaultInterferenceSettings, judgeInterference } from '../../src/core/interference';
import { nodeMagneticModel } from '../../src/node/node-model';
import { attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../../src/sim/scenario';

const model = nodeMagneticModel();
const WHEN = Date.UTC(2026, 5, 1);
const HELSINKI = { lat: 60.17, lon: 24.94 };
/** The tyrex room's place: a dip of 61°, so the horizontal field is half the whole. */
const GRENOBLE = { lat: 45.19, lon: 5.73 };

interface Out {
  tS: number;
  err: number;
  disturbed: boolean;
  accuracy: number | null;
  heading: number | null;
  noHeading: string | null;
}

/**
 * A phone held still at heading 70° (slowly swaying ±10° so the gyroscope has work), for 40 s;
 * `extraUt(t)` is added to the field in the device frame (the disturbance).
 */
function run(gyro: boolean, extraUt: (tS: number) => [number, number, number], place = HELSINKI): Out[] {
  const e = new CompassEngine({ backgroundCalibration: false }, model);
  e.position(place.lat, place.lon, 0, WHEN);
  const here = model.fieldAt(place.lat, place.lon, 0, WHEN);
  const field = worldField(here.declinationDeg, here.inclinationDeg, here.totalIntensityUt);
  const r = rng(3);
  const out: Out[] = [];
  const yawAt = (tS: number) => 70 + 10 * Math.sin((2 * Math.PI * tS) / 8);
  for (let k = 0; k <= 40 * 100; k++) {
    const tS = k / 100,
      tMs = 1000 + k * 10;
    const att = attitude(yawAt(tS), 4, -3);
    const { mag, acc } = readings(att, field);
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
      // A missing heading is an infinite error (headingError), never within any accuracy.
      out.push({
        tS,
        err: headingError(s.headingDeg, truth),
        disturbed: s.disturbed,
        accuracy: s.accuracyDeg,
        heading: s.headingDeg,
        noHeading: s.noHeadingReason,
      });
    }
  }
  return out;
}

const during = (o: Out[], a: number, b: number) => o.filter((x) => x.tS >= a && x.tS < b);
/** Within the stated accuracy: a missing heading (an infinite error) or a missing accuracy never is. */
const within = (x: Out) => x.accuracy !== null && x.err <= x.accuracy;
/** The stated accuracy, NaN where none was stated (so that no comparison with it holds). */
const acc = (x: Out) => x.accuracy ?? NaN;
const worst = (o: Out[]) => Math.max(...o.map((x) => x.err));
const ZERO: [number, number, number] = [0, 0, 0];

describe('interference', () => {
  it('clean: never flagged, and the stated accuracy covers the error', () => {
    for (const gyro of [true, false]) {
      const o = during(
        run(gyro, () => ZERO),
        3,
        40,
      );
      expect(o.filter((x) => x.disturbed).length).toBe(0);
      expect(o.filter(within).length / o.length).toBeGreaterThan(0.68);
    }
  });

  it('a magnet brought close and left there (a 30 µT step at 10-25 s): flagged throughout; the gyroscope carries the heading; without one it is held at most 3 s, then, bent past following, there is none', () => {
    const magnet = (tS: number): [number, number, number] => (tS >= 10 && tS < 25 ? [30, -15, -25] : ZERO);
    for (const gyro of [true, false]) {
      const o = run(gyro, magnet);
      const d = during(o, 10, 25);
      expect(d.every((x) => x.disturbed)).toBe(true);
      const cleanAcc = during(o, 3, 10).reduce((a, x) => a + acc(x), 0) / during(o, 3, 10).length;
      if (gyro) {
        // The swaying phone is followed through it; the stated accuracy does not narrow while
        // only the gyroscope carries the heading, and covers the error.
        expect(worst(d)).toBeLessThan(2);
        expect(Math.min(...d.map((x) => acc(x)))).toBeGreaterThanOrEqual(0.95 * cleanAcc);
        expect(d.every(within)).toBe(true);
      } else {
        // Held for the first seconds (the sway shows as error, inside the stated accuracy) ...
        const held = during(o, 10, 10 + defaultTiltCompassSettings.maxHoldS);
        expect(new Set(held.map((x) => x.heading)).size).toBe(1);
        expect(held.every(within)).toBe(true);
        // ... then this field (a disturbance of at least 25 µT beside a 14 µT horizontal field) is
        // too bent to follow: no heading, and the reason, rather than a needle 150° off.
        const after = during(o, 10 + defaultTiltCompassSettings.maxHoldS + 0.5, 25);
        expect(after.every((x) => x.heading === null && x.noHeading === 'disturbed-field')).toBe(true);
      }
      // Cleared within a couple of seconds of the magnet going, and no jump on the way back:
      // no worse than the same phone with no magnet at all.
      expect(during(o, 27, 40).every((x) => !x.disturbed)).toBe(true);
      expect(worst(during(o, 27, 40))).toBeLessThan(
        worst(
          during(
            run(gyro, () => ZERO),
            27,
            40,
          ),
        ) + 1,
      );
      console.log(
        `magnet step, ${gyro ? 'gyroscope' : 'no gyroscope'}: worst error during ${worst(d).toFixed(2)}°, after ${worst(during(o, 27, 40)).toFixed(2)}°`,
      );
    }
  });

  it('without a gyroscope a lasting disturbance small beside the horizontal field (15 µT straight down a flat phone where H is 23 µT) is held for 3 s, then followed again, still flagged, with the ± widened to cover it', () => {
    // Along the device's z, which is nearly vertical: the strength is 28% off, the direction barely.
    const magnet = (tS: number): [number, number, number] => (tS >= 10 && tS < 30 ? [0, 0, -15] : ZERO);
    const o = run(false, magnet, GRENOBLE);
    const following = during(o, 10 + defaultTiltCompassSettings.maxHoldS + 0.5, 30);
    // Not a frozen needle: it moves with the swaying phone again.
    const headings = following.map((x) => x.heading!);
    expect(Math.max(...headings) - Math.min(...headings)).toBeGreaterThan(10);
    expect(following.every((x) => x.disturbed && x.heading !== null)).toBe(true);
    expect(following.filter(within).length / following.length).toBeGreaterThan(0.68);
  });

  it('a magnet there from the start (the app opened beside it): no heading until the field is clean, then trusted within two seconds', () => {
    // The first readings are disturbed, so they say nothing about the Earth's field; a heading
    // started from them has nothing to show. The clean field that follows is not a "sudden
    // change" from them.
    const magnet = (tS: number): [number, number, number] => (tS < 3 ? [30, -15, -25] : ZERO);
    for (const gyro of [true, false]) {
      const o = run(gyro, magnet);
      expect(during(o, 0, 3).every((x) => x.disturbed && x.heading === null)).toBe(true);
      expect(during(o, 5, 40).every((x) => !x.disturbed && x.heading !== null)).toBe(true);
      const clean = during(
        run(gyro, () => ZERO),
        8,
        40,
      );
      expect(worst(during(o, 8, 40))).toBeLessThan(worst(clean) + 1);
      // And says so: the accuracy is soon what the same phone states with no magnet, and covers.
      const cleanAcc = Math.max(...clean.map((x) => acc(x))) + 1;
      expect(Math.max(...during(o, 8, 40).map((x) => acc(x)))).toBeLessThan(cleanAcc);
      expect(during(o, 5, 40).every(within)).toBe(true);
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
    const meanAcc = (a: number, b: number) => during(o, a, b).reduce((s, x) => s + acc(x), 0) / during(o, a, b).length;
    expect(meanAcc(12, 14)).toBeGreaterThan(meanAcc(3, 5));
    expect(o.at(-1)!.disturbed).toBe(true);
    // Honest throughout: the error stays inside the stated accuracy.
    const d = during(o, 3, 40);
    expect(d.filter(within).length / d.length).toBeGreaterThan(0.9);
  });
});

describe('the innovation gate on its own', () => {
  it('a heading about one gate off (noise carrying the disagreement back and forth across 3σ) is still realigned after the wait', () => {
    // Clean strength and dip, a gyroscope, a heading that has agreed with the field before (so
    // it is defended for a few seconds) and now disagrees by 3σ ± 0.4σ at 10 Hz.
    const s = createInterference();
    const r = createFieldReading();
    Object.assign(r, { fieldUt: 50, dipDeg: 70, dipTrusted: true, modelFieldUt: 50, modelDipDeg: 70, gyro: true, headingSdDeg: 1, verifiable: false });
    let t = 0;
    for (; t < 2000; t += 100) {
      r.tMs = t;
      r.innovationSigmas = 0.5;
      judgeInterference(s, r);
    }
    expect(s.agreedOnce).toBe(true);
    let realignedAtMs = Infinity;
    const noise = rng(4);
    for (const start = t; t < start + 15_000; t += 100) {
      r.tMs = t;
      r.innovationSigmas = 3 + 0.4 * (2 * noise.uniform() - 1);
      judgeInterference(s, r);
      if (s.realign) {
        realignedAtMs = t - start;
        break;
      }
    }
    expect(realignedAtMs).toBeGreaterThanOrEqual(defaultInterferenceSettings.realignAfterS * 1000);
    expect(realignedAtMs).toBeLessThan(defaultInterferenceSettings.realignAfterS * 1000 + 1000);
  });

  it('a field that disagrees with the heading but agrees now and then still corrects it: the disagreeing readings are left out, not the field', () => {
    const s = createInterference();
    const r = createFieldReading();
    Object.assign(r, { fieldUt: 50, dipDeg: 70, dipTrusted: true, modelFieldUt: 50, modelDipDeg: 70, gyro: true, headingSdDeg: 1, verifiable: false });
    let used = 0;
    for (let t = 0; t < 10_000; t += 100) {
      r.tMs = t;
      r.innovationSigmas = (t / 100) % 2 === 0 ? 4 : 1;
      judgeInterference(s, r);
      if (s.use) used++;
    }
    // Every agreeing reading is used; a heading innovation alone starts no disturbance.
    expect(used).toBeGreaterThanOrEqual(49);
  });
});
