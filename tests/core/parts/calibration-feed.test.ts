import { describe, expect, it } from 'vitest';
import { copyCalibration, createIdentityCalibration } from '../../../src/core/calibration/model';
import { updateGravity } from '../../../src/core/gravity';
import {
  calibrationResidualUt,
  createCalibrationFeed,
  defaultCalibrationFeedSettings,
  feedCalibration,
  keepFromCalibration,
  useCalibration,
} from '../../../src/core/parts/calibration-feed';
import type { EngineParts } from '../../../src/core/parts/parts';
import { type V3, attitude, readings, worldField } from '../../../src/sim/scenario';
import { partsWith } from '../../helpers/engine-parts';

const EARTH_UT = 50;

/** A calibration in use that has fitted this place's field, and a local field the judge has learned. */
function calibratedAt(p: EngineParts, localUt = EARTH_UT): void {
  const cal = copyCalibration(createIdentityCalibration());
  cal.quality = 'good';
  cal.fieldStrengthUt = localUt;
  cal.fitErrorPercent = 1;
  cal.solver = 4;
  useCalibration(p, cal);
  p.interference.localFieldUt = localUt;
}

/** Whether a reading of strength `fieldUt`, every 100 ms from `fromMs` to `toMs`, is kept from the calibration; the first and last verdicts. */
function verdicts(p: EngineParts, fieldUt: number, fromMs: number, toMs: number): boolean[] {
  const out: boolean[] = [];
  for (let t = fromMs; t <= toMs; t += 100) {
    p.state.fieldUt = fieldUt;
    out.push(keepFromCalibration(p, t));
  }
  return out;
}

describe('calibration feed: which readings teach the calibration', () => {
  it("a reading 30 % stronger than the local field (a magnet's) is kept out", () => {
    const p = partsWith();
    calibratedAt(p);
    expect(verdicts(p, 1.3 * EARTH_UT, 0, 10_000).every((kept) => kept)).toBe(true);
  });

  it('readings within the sample share of the local field teach it', () => {
    const p = partsWith();
    calibratedAt(p);
    // A calibration's own residual leaves a few per cent: 5 % off is still the Earth's field.
    expect(verdicts(p, 0.95 * EARTH_UT, 0, 5000).some((kept) => kept)).toBe(false);
    expect(verdicts(p, 1.05 * EARTH_UT, 5100, 10_000).some((kept) => kept)).toBe(false);
  });

  it('off for most of half a minute, the calibration itself is what is wrong (a new case): the readings are let in again', () => {
    const p = partsWith();
    calibratedAt(p);
    // The phone went into a case with a magnet in its clasp: every reading now 30 % off.
    const v = verdicts(p, 1.3 * EARTH_UT, 0, 40_000);
    const firstLetInS = v.indexOf(false) / 10;
    // Not at once (a magnet passing by must not teach), but before half a minute is out.
    expect(firstLetInS).toBeGreaterThan(15);
    expect(firstLetInS).toBeLessThan(30);
    expect(v.slice(v.indexOf(false)).every((kept) => !kept)).toBe(true);
  });

  it('a flagged sudden jump is kept out even at the local strength', () => {
    const p = partsWith();
    calibratedAt(p);
    p.interference.fieldDisturbed = true;
    p.interference.fieldReason = 'sudden-change';
    expect(verdicts(p, EARTH_UT, 0, 1000).every((kept) => kept)).toBe(true);
  });

  it('before any calibration, or any local field, nothing is kept out (there is nothing to protect yet)', () => {
    const p = partsWith();
    p.interference.localFieldUt = EARTH_UT;
    expect(verdicts(p, 2 * EARTH_UT, 0, 1000).some((kept) => kept)).toBe(false);
    const q = partsWith();
    calibratedAt(q);
    q.interference.localFieldUt = NaN;
    expect(verdicts(q, 2 * EARTH_UT, 0, 1000).some((kept) => kept)).toBe(false);
  });

  it('a phone turned through many orientations with a hard iron of (22, −14, 9) µT has that offset found and taken into use', () => {
    const p = partsWith();
    const hardIronUt: V3 = [22, -14, 9];
    const field = worldField(8, 60, EARTH_UT);
    for (let t = 0; t <= 30_000; t += 50) {
      const s = t / 1000;
      const r = attitude(47 * s, 75 * Math.sin(0.31 * s), 70 * Math.sin(0.53 * s + 1));
      const { mag, acc } = readings(r, field);
      updateGravity(p.gravity, t, acc[0], acc[1], acc[2]);
      feedCalibration(p, t, mag[0] + hardIronUt[0], mag[1] + hardIronUt[1], mag[2] + hardIronUt[2]);
    }
    const cal = p.feed.calibration;
    expect(cal.quality).not.toBe('none');
    expect(p.state.calibrationVersion).toBeGreaterThan(0);
    expect(Math.hypot(cal.offsetUt[0] - hardIronUt[0], cal.offsetUt[1] - hardIronUt[1], cal.offsetUt[2] - hardIronUt[2])).toBeLessThan(1);
    expect(Math.abs(cal.fieldStrengthUt - EARTH_UT)).toBeLessThan(1);
  });

  it('with background calibration turned off nothing is learned', () => {
    const p = partsWith({ backgroundCalibration: false });
    expect(p.feed.calibrator).toBeNull();
    updateGravity(p.gravity, 0, 0, 0, 9.8);
    feedCalibration(p, 0, 30, 0, -40);
    expect(p.state.calibrationSamples).toBe(0);
  });

  it("the residual credited: the OS's own calibration's before a fit, the fit's error (with a floor) after", () => {
    const f = createCalibrationFeed(true, {});
    expect(calibrationResidualUt(f)).toBe(defaultCalibrationFeedSettings.uncalibratedResidualUt);
    f.calibration = { ...createIdentityCalibration(), quality: 'good', fieldStrengthUt: 50, fitErrorPercent: 2 };
    expect(calibrationResidualUt(f)).toBeCloseTo(1, 12); // 2 % of 50 µT
    f.calibration.fitErrorPercent = 0.1;
    expect(calibrationResidualUt(f)).toBe(defaultCalibrationFeedSettings.minResidualUt); // 0.05 µT is not believed
  });

  it('a calibration taken into use is a copy, counted, and its quality reported', () => {
    const p = partsWith();
    const cal = { ...createIdentityCalibration(), quality: 'provisional' as const, fieldStrengthUt: 48 };
    useCalibration(p, cal);
    cal.offsetUt[0] = 99; // the caller's object changes later
    expect(p.feed.calibration.offsetUt[0]).toBe(0);
    expect(p.state.calibration).toBe('provisional');
    expect(p.state.calibrationVersion).toBe(1);
  });
});
