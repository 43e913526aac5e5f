import { describe, expect, it } from 'vitest';
import { updateAccuracy } from '../../../src/core/accuracy';
import { copyCalibration, createIdentityCalibration } from '../../../src/core/calibration/model';
import { accuracyInputs } from '../../../src/core/parts/accuracy-inputs';
import { useCalibration } from '../../../src/core/parts/calibration-feed';
import type { EngineParts } from '../../../src/core/parts/parts';
import { attitude, readings, worldField } from '../../../src/sim/scenario';
import { partsWith, wmm2025 } from '../../helpers/engine-parts';

const DIP_DEG = 70,
  STRENGTH_UT = 52;
const H_UT = STRENGTH_UT * Math.cos((DIP_DEG * Math.PI) / 180); // 17.8 µT
const deg = (rad: number) => (rad * 180) / Math.PI;

/** A phone measuring the Earth's field, as a path leaves the tilt and the state before it asks for the inputs. */
function measuring(p: EngineParts): void {
  const { mag, acc } = readings(attitude(33, 12, -8), worldField(3, DIP_DEG, STRENGTH_UT));
  p.tiltFn(p.tilt, mag, acc, 'screen-up', 0, p.tiltSettings);
  p.state.fieldUt = p.tilt.fieldUt;
  p.state.dipDeg = p.tilt.dipDeg;
}

describe("accuracy inputs: what the stated ± is made of, from this reading's parts", () => {
  it("an uncalibrated phone is credited the OS calibration's 2 µT residual, so its ± is at least what 2 µT does across this horizontal field", () => {
    const p = partsWith();
    measuring(p);
    const a = accuracyInputs(p, 1000, 1);
    expect(a.tMs).toBe(1000);
    expect(a.residualUt).toBe(2);
    expect(a.fieldUt).toBeCloseTo(STRENGTH_UT, 9);
    expect(a.dipDeg).toBeCloseTo(DIP_DEG, 9);
    expect(a.horizontalFieldUt).toBeCloseTo(H_UT, 9);
    expect(a.horizontalShare).toBe(1);
    a.fused = false;
    expect(updateAccuracy(p.accuracy, a)).toBeGreaterThanOrEqual(deg(Math.asin(2 / H_UT)));
  });

  it("a fitted calibration's residual is its fit error across the field it fitted", () => {
    const p = partsWith();
    const cal = copyCalibration(createIdentityCalibration());
    cal.quality = 'good';
    cal.fieldStrengthUt = STRENGTH_UT;
    cal.fitErrorPercent = 1.5;
    useCalibration(p, cal);
    measuring(p);
    expect(accuracyInputs(p, 0, 1).residualUt).toBeCloseTo(0.015 * STRENGTH_UT, 12);
  });

  it("the model's field is given where there is a position, and unknown (NaN, never 0) where there is none", () => {
    const p = partsWith();
    measuring(p);
    let a = accuracyInputs(p, 0, 1);
    expect(a.modelFieldUt).toBeNaN();
    expect(a.modelDipDeg).toBeNaN();
    expect(a.localFieldUt).toBeNaN(); // nothing learned yet
    const model = wmm2025();
    p.state.field = model.fieldAt(69.65, 18.96, 0, Date.UTC(2026, 3, 1)); // Tromsø
    a = accuracyInputs(p, 0, 1);
    expect(a.modelFieldUt).toBe(p.state.field.totalIntensityUt);
    expect(a.modelDipDeg).toBe(p.state.field.inclinationDeg);
  });

  it("the local field's scatter is given as standard deviations; the judge's verdict is passed on", () => {
    const p = partsWith();
    measuring(p);
    p.interference.localFieldVarUt2 = 2.25;
    p.interference.localDipVarDeg2 = 0.16;
    p.state.disturbed = true;
    const a = accuracyInputs(p, 0, 0.7);
    expect(a.localFieldSdUt).toBeCloseTo(1.5, 12);
    expect(a.localDipSdDeg).toBeCloseTo(0.4, 12);
    expect(a.disturbed).toBe(true);
    expect(a.horizontalShare).toBe(0.7);
  });

  it("what one path added for its reading does not carry into the next reading's (one object, reused)", () => {
    const p = partsWith();
    measuring(p);
    const a = accuracyInputs(p, 0, 1);
    a.bendDeg = 30;
    a.heldS = 2.5;
    a.headingSdDeg = 12;
    a.innovationDeg = 40;
    a.shakeTiltRad = 0.3;
    a.directionScatterRad = 0.2;
    a.filterNoiseDeg = 5;
    a.platformScatterDeg = 9;
    const b = accuracyInputs(p, 100, 1);
    expect(b).toBe(a);
    expect([b.bendDeg, b.heldS, b.headingSdDeg, b.shakeTiltRad, b.directionScatterRad, b.filterNoiseDeg]).toEqual([0, 0, 0, 0, 0, 0]);
    expect(b.innovationDeg).toBeNaN();
    expect(b.platformScatterDeg).toBeNaN();
  });
});
