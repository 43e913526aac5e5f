import { describe, expect, it } from 'vitest';
import { createTiltResult, tiltHeadingEuler, tiltHeadingVector } from '../../src/core/tilt';
import type { Axis, ScreenAngleDeg } from '../../src/core/frames';
import { attitude, headingError, magneticHeadingOf, readings, referenceDevice, rng, worldField } from '../../src/sim/scenario';

const PLACES = [
  { name: 'Espoo 60°N', d: 9.6, i: 74.5, f: 52.3 },
  { name: 'Cape Town 34°S', d: -25.5, i: -65.0, f: 25.6 },
  { name: 'equator', d: 0.5, i: -20.0, f: 32.0 },
  { name: 'Longyearbyen 78°N', d: 11.8, i: 82.3, f: 55.4 },
];
const ANGLES: ScreenAngleDeg[] = [0, 90, 180, 270];
const out = createTiltResult();

function both(yaw: number, pitch: number, roll: number, axis: Axis, angle: ScreenAngleDeg, p = PLACES[0]) {
  const r = attitude(yaw, pitch, roll);
  const { mag, acc } = readings(r, worldField(p.d, p.i, p.f));
  const truth = magneticHeadingOf(r, referenceDevice(axis, angle), p.d);
  const v = tiltHeadingVector(out, mag, acc, axis, angle);
  const vector = v.valid ? v.headingDeg : null;
  const e = tiltHeadingEuler(out, mag, acc, axis, angle);
  const euler = e.valid ? e.headingDeg : null;
  return { truth, vector, euler };
}

describe('tilt compensation against physical scenarios', () => {
  it('flat, screen up: the heading of the top edge all the way round, at every place', () => {
    for (const p of PLACES) {
      for (let h = 0; h < 360; h += 15) {
        const { truth, vector, euler } = both(h + p.d, 0, 0, 'screen-up', 0, p);
        // The top edge points at true heading h + d, i.e. magnetic heading h.
        expect(truth).toBeCloseTo(((h % 360) + 360) % 360, 9);
        expect(headingError(vector, truth!)).toBeLessThan(1e-9);
        expect(headingError(euler, truth!)).toBeLessThan(1e-9);
      }
    }
  });

  it('top edge at magnetic north reads 0°, at magnetic east 90° (AN4248 sign checks)', () => {
    const p = PLACES[0];
    expect(both(p.d, 0, 0, 'screen-up', 0).vector).toBeCloseTo(0, 9);
    expect(both(p.d + 90, 0, 0, 'screen-up', 0).vector).toBeCloseTo(90, 9);
    expect(both(p.d + 90, 0, 0, 'screen-up', 0).euler).toBeCloseTo(90, 9);
  });

  it('pitch and roll to ±80°, all headings: both forms agree with the truth', () => {
    for (let pitch = -80; pitch <= 80; pitch += 20) {
      for (let roll = -80; roll <= 80; roll += 20) {
        for (let yaw = 0; yaw < 360; yaw += 45) {
          const { truth, vector, euler } = both(yaw, pitch, roll, 'screen-up', 0);
          expect(headingError(vector, truth!)).toBeLessThan(1e-8);
          expect(headingError(euler, truth!)).toBeLessThan(1e-8);
        }
      }
    }
  });

  it('upside down (roll ±180°, screen facing the ground) still gives the top edge, no east/west swap', () => {
    for (const roll of [180, -180, 170, -170]) {
      for (let yaw = 0; yaw < 360; yaw += 30) {
        const { truth, vector, euler } = both(yaw, 10, roll, 'screen-up', 0);
        expect(headingError(vector, truth!)).toBeLessThan(1e-8);
        expect(headingError(euler, truth!)).toBeLessThan(1e-8);
      }
    }
  });

  it('all four screen angles: the heading is that of the screen top as the user sees it', () => {
    for (const angle of ANGLES) {
      for (let yaw = 0; yaw < 360; yaw += 30) {
        const { truth, vector, euler } = both(yaw, -15, 12, 'screen-up', angle);
        expect(headingError(vector, truth!)).toBeLessThan(1e-8);
        expect(headingError(euler, truth!)).toBeLessThan(1e-8);
      }
      // Flat with the top edge at magnetic north: at 90° the device is turned counter-clockwise,
      // so the screen's top is its right edge, which points magnetic east.
      const flat = both(PLACES[0].d, 0, 0, 'screen-up', angle);
      expect(flat.vector).toBeCloseTo(angle, 9);
    }
  });

  it('upright holds (camera), tipped past vertical too, all screen angles', () => {
    for (const angle of ANGLES) {
      for (const pitch of [60, 80, 90, 100, 120]) {
        for (let yaw = 0; yaw < 360; yaw += 30) {
          const { truth, vector, euler } = both(yaw, pitch, 5, 'camera', angle);
          expect(headingError(vector, truth!)).toBeLessThan(1e-8);
          expect(headingError(euler, truth!)).toBeLessThan(1e-8);
        }
      }
    }
  });

  it("AN4248's singular attitudes: pitch ±90° has no top-edge heading in either form, and no NaN", () => {
    for (const pitch of [90, -90]) {
      const r = attitude(40, pitch, 0);
      const { mag, acc } = readings(r, worldField(5, 60, 50));
      const v = tiltHeadingVector(out, mag, acc, 'screen-up', 0);
      expect(v.valid).toBe(false);
      expect(Number.isNaN(v.headingDeg)).toBe(false);
      const e = tiltHeadingEuler(out, mag, acc, 'screen-up', 0);
      expect(e.valid).toBe(false);
      expect(Number.isNaN(e.headingDeg)).toBe(false);
      // The camera direction is horizontal there and the vector form reads it exactly.
      const cam = tiltHeadingVector(out, mag, acc, 'camera', 0);
      expect(cam.valid).toBe(true);
      expect(headingError(cam.headingDeg, magneticHeadingOf(r, [0, 0, -1], 5)!)).toBeLessThan(1e-9);
    }
  });

  it('near the dead angle the top-edge heading amplifies accelerometer noise; the camera axis does not', () => {
    // 6° from vertical, top edge up: the top edge still has a heading, but a 0.1 m/s² wobble in
    // gravity moves it (in AN4248 terms: the roll, and so the yaw) by degrees, in both forms.
    // The camera axis, which auto picks here, is horizontal and moves only by the unavoidable tilt-error share.
    const r = attitude(30, 84, 0);
    const p = PLACES[0];
    const { mag, acc } = readings(r, worldField(p.d, p.i, p.f));
    const noisy: [number, number, number] = [acc[0] + 0.1, acc[1], acc[2]];
    for (const form of [tiltHeadingEuler, tiltHeadingVector]) {
      const top0 = form(out, mag, acc, 'screen-up', 0).headingDeg;
      const top1 = form(out, mag, noisy, 'screen-up', 0).headingDeg;
      const cam0 = form(out, mag, acc, 'camera', 0).headingDeg;
      const cam1 = form(out, mag, noisy, 'camera', 0).headingDeg;
      // A tilt error δ always costs about δ·tan(dip) on a horizontal axis (here 0.58° × 3.6);
      // near vertical the top edge loses several times that.
      expect(headingError(top0, top1)).toBeGreaterThan(3 * headingError(cam0, cam1));
    }
  });

  it('field parallel to gravity (a magnetic pole) and free fall give no heading, never NaN', () => {
    const r = attitude(0, 0, 0);
    const { acc } = readings(r, worldField(0, 90, 55));
    const polar = tiltHeadingVector(out, [0, 0, -55], acc, 'screen-up', 0);
    expect(polar.valid).toBe(false);
    expect(tiltHeadingEuler(out, [0, 0, -55], acc, 'screen-up', 0).valid).toBe(false);
    expect(tiltHeadingVector(out, [10, 20, -30], [0, 0, 0], 'screen-up', 0).valid).toBe(false);
    expect(tiltHeadingVector(out, [0, 0, 0], [0, 0, 9.8], 'screen-up', 0).valid).toBe(false);
    expect(tiltHeadingVector(out, [NaN, 1, 1], [0, 0, 9.8], 'screen-up', 0).valid).toBe(false);
    expect(Number.isNaN(out.headingDeg)).toBe(false);
  });

  it('random attitudes: the vector form matches the truth wherever the reference direction is not near vertical', () => {
    const rand = rng(42);
    let checked = 0;
    for (let k = 0; k < 5000; k++) {
      const yaw = rand.uniform() * 360,
        pitch = rand.uniform() * 360 - 180,
        roll = rand.uniform() * 360 - 180;
      const axis: Axis = rand.uniform() < 0.5 ? 'screen-up' : 'camera';
      const angle = ANGLES[Math.floor(rand.uniform() * 4)];
      const p = PLACES[k % PLACES.length];
      const r = attitude(yaw, pitch, roll);
      const { mag, acc } = readings(r, worldField(p.d, p.i, p.f));
      const v = tiltHeadingVector(out, mag, acc, axis, angle);
      const truth = magneticHeadingOf(r, referenceDevice(axis, angle), p.d);
      if (v.horizontalShare > 0.2) {
        expect(v.valid).toBe(true);
        expect(headingError(v.headingDeg, truth!)).toBeLessThan(1e-7);
        checked++;
      }
    }
    expect(checked).toBeGreaterThan(3000);
  });

  it('reports the dip and the field strength the scenario was built with', () => {
    for (const p of PLACES) {
      const { mag, acc } = readings(attitude(33, 20, -40), worldField(p.d, p.i, p.f));
      tiltHeadingVector(out, mag, acc, 'screen-up', 0);
      expect(out.dipDeg).toBeCloseTo(p.i, 9);
      expect(out.fieldUt).toBeCloseTo(p.f, 9);
      expect(out.horizontalFieldUt).toBeCloseTo(p.f * Math.cos((p.i * Math.PI) / 180), 9);
    }
  });
});
