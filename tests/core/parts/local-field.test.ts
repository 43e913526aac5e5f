import { describe, expect, it } from 'vitest';
import { bendDeg, fieldReading, noteLocalField } from '../../../src/core/parts/local-field';
import type { EngineParts } from '../../../src/core/parts/parts';
import { type V3, attitude, readings, rng, worldField } from '../../../src/sim/scenario';
import { partsWith, wmm2025 } from '../../helpers/engine-parts';

const DIP_DEG = 62,
  STRENGTH_UT = 48;
const EARTH = worldField(5, DIP_DEG, STRENGTH_UT);
const H_UT = STRENGTH_UT * Math.cos((DIP_DEG * Math.PI) / 180);
const deg = (rad: number) => (rad * 180) / Math.PI;

/** The judge has learned the Earth's field here as the local one (strength and dip). */
function learned(p: EngineParts): void {
  p.interference.localFieldUt = STRENGTH_UT;
  p.interference.localDipDeg = DIP_DEG;
  p.interference.localDipKnown = true;
}

/** The strength and dip a phone in attitude `r` measures of the world-frame field `b` (what the paths put in the state). */
function measure(p: EngineParts, r: ReturnType<typeof attitude>, b: V3): void {
  const { mag, acc } = readings(r, b);
  p.tiltFn(p.tilt, mag, acc, 'screen-up', 0, p.tiltSettings);
  p.state.fieldUt = p.tilt.fieldUt;
  p.state.dipDeg = p.tilt.dipDeg;
}

const plus = (a: V3, b: V3): V3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];

describe('local field: how far a reading may be bent from the field learned here', () => {
  it('the local field itself, in any pose, is bent by nothing', () => {
    const p = partsWith();
    learned(p);
    for (const r of [attitude(0, 0, 0), attitude(137, 30, -20), attitude(250, 80, 0)]) {
      measure(p, r, EARTH);
      expect(bendDeg(p)).toBeLessThan(1e-6);
    }
  });

  it("a disturbance in the field's own vertical plane (no heading change) shows its whole size, asin(|d| / H)", () => {
    const p = partsWith();
    learned(p);
    const north: V3 = [Math.sin((5 * Math.PI) / 180), Math.cos((5 * Math.PI) / 180), 0];
    for (const [sizeUt, dir] of [
      [4, north],
      [8, [0, 0, 1]],
      [6, [0, 0, -1]],
      [5, [-north[0], -north[1], 0]],
    ] as [number, V3][]) {
      measure(p, attitude(40, 10, 5), plus(EARTH, [sizeUt * dir[0], sizeUt * dir[1], sizeUt * dir[2]]));
      expect(bendDeg(p)).toBeCloseTo(deg(Math.asin(sizeUt / H_UT)), 6);
    }
  });

  it('never claims more bend than the disturbance could make across the field: bendDeg ≤ asin(|d| / H) for any d', () => {
    const p = partsWith();
    learned(p);
    const g = rng(19);
    for (let i = 0; i < 200; i++) {
      const sizeUt = 0.5 + 15 * g.uniform();
      const u: V3 = [g.normal(), g.normal(), g.normal()];
      const n = Math.hypot(...u);
      measure(
        p,
        attitude(360 * g.uniform(), 60 * g.uniform() - 30, 60 * g.uniform() - 30),
        plus(EARTH, [(sizeUt * u[0]) / n, (sizeUt * u[1]) / n, (sizeUt * u[2]) / n]),
      );
      const b = bendDeg(p);
      expect(b).toBeGreaterThanOrEqual(0);
      expect(b).toBeLessThanOrEqual(deg(Math.asin(sizeUt / H_UT)) + 1e-9);
    }
  });

  it('is a lower bound, not the heading error: a field turned about the vertical keeps strength and dip, and shows no bend', () => {
    // A disturbance that turns the horizontal field by 20° without changing its size (|d| = 2H·sin 10°)
    // turns the heading by 20°, and no reading can tell: bendDeg says how big the least disturbance
    // that explains the reading is, as a heading error; the real one may be bigger.
    const p = partsWith();
    learned(p);
    measure(p, attitude(0, 0, 0), worldField(25, DIP_DEG, STRENGTH_UT));
    expect(bendDeg(p)).toBeLessThan(1e-6);
  });

  it('before the dip is learned, the strength alone is measured', () => {
    const p = partsWith();
    learned(p);
    p.interference.localDipKnown = false;
    // The reading's own dip stands in for the local one: only the strength's difference counts,
    // across the horizontal field a local field of that dip would have.
    measure(p, attitude(0, 0, 0), plus(EARTH, [6, 0, -3]));
    const strengthOffUt = Math.abs(p.state.fieldUt - STRENGTH_UT);
    const hAtThatDipUt = STRENGTH_UT * Math.cos((p.state.dipDeg * Math.PI) / 180);
    expect(bendDeg(p)).toBeCloseTo(deg(Math.asin(strengthOffUt / hAtThatDipUt)), 6);
  });

  it('no local field learned yet: no bend is claimed', () => {
    const p = partsWith();
    measure(p, attitude(0, 0, 0), plus(EARTH, [20, 0, 0]));
    expect(bendDeg(p)).toBe(0);
  });

  it("the judge's reading carries this reading's strength and dip, and the model's field where there is a position", () => {
    const model = wmm2025();
    const p = partsWith({}, model);
    measure(p, attitude(10, 0, 0), EARTH);
    const r = fieldReading(p, 1234, 3, true);
    expect(r.tMs).toBe(1234);
    expect(r.fieldUt).toBeCloseTo(STRENGTH_UT, 9);
    expect(r.dipDeg).toBeCloseTo(DIP_DEG, 9);
    expect(r.dipSlackDeg).toBe(3);
    expect(r.dipTrusted).toBe(true);
    expect(r.modelFieldUt).toBeNaN();
    p.state.field = model.fieldAt(60.17, 24.94, 0, Date.UTC(2026, 0, 1));
    const withModel = fieldReading(p, 1300, 3, false);
    expect(withModel.modelFieldUt).toBe(p.state.field.totalIntensityUt);
    expect(withModel.modelDipDeg).toBe(p.state.field.inclinationDeg);
  });

  it('the state reports the local field the judge learned; its dip only once learned from a trusted tilt', () => {
    const p = partsWith();
    learned(p);
    p.interference.localDipKnown = false;
    noteLocalField(p);
    expect(p.state.localFieldUt).toBe(STRENGTH_UT);
    expect(p.state.localDipDeg).toBeNaN();
    p.interference.localDipKnown = true;
    noteLocalField(p);
    expect(p.state.localDipDeg).toBe(DIP_DEG);
  });
});
