/**
 * The sun check end to end in Node: a compass with a known error (a declination typed 4° too far
 * east, as from an old paper map) aimed at the sun at a known time and place, by the top edge of a
 * flat phone and through the camera of an upright one, with the user's own aiming error. The
 * check must recover the error within the uncertainty it states.
 */
import { describe, expect, it } from 'vitest';
import { nodeMagneticModel } from '../../src/node/node-model';
import { CompassEngine, createIdentityCalibration } from '../../src/core';
import { attitude, readings, rng, worldField } from '../../src/sim/scenario';
import { skyAt } from '../../src/nav/sky';
import { checkAgainstSun, type SightingAxis } from '../../src/nav/sun-check';

const model = nodeMagneticModel();
const LAT = 60.2055,
  LON = 24.6559;
const WHEN = Date.UTC(2026, 5, 1, 6, 0); // 09:00 in Espoo: the sun in the east, about 35° up

describe('the sun check', () => {
  for (const [axis, aimErrorDeg] of [
    ['top-edge', 1.5],
    ['camera', -0.5],
  ] as Array<[SightingAxis, number]>) {
    it(`${axis}: a compass 4° off is found 4° off, within the stated uncertainty`, () => {
      const sky = skyAt(WHEN, LAT, LON);
      expect(sky.sun.altitudeDeg).toBeGreaterThan(20);
      const f = model.fieldAt(LAT, LON, 0, WHEN)!;
      const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
      const e = new CompassEngine({ backgroundCalibration: false });
      // A phone calibrated earlier (the iron here is none): a good 10-parameter fit of this field.
      e.setCalibration({
        ...createIdentityCalibration(),
        fieldStrengthUt: f.totalIntensityUt,
        fitErrorPercent: 1,
        quality: 'good',
        solver: 10,
        samplesUsed: 300,
        coverage: 0.9,
      });
      e.position(LAT, LON, 0, WHEN);
      e.setManualDeclination(f.declinationDeg + 4); // the compass now reads 4° too far east
      // The phone as the user aims it: flat, top edge at the sun (with their aiming error), or upright with the camera on it.
      const aimedDeg = sky.sun.azimuthDeg + aimErrorDeg;
      const r = axis === 'top-edge' ? attitude(aimedDeg, 0, 0) : attitude(aimedDeg, 90 + sky.sun.altitudeDeg, 0);
      const noise = rng(15);
      const { mag, acc } = readings(r, field);
      const headingsDeg: Array<number | null> = [];
      for (let t = 0; t < 3000; t += 20) {
        e.accelerometer(t, acc[0] + 0.02 * noise.normal(), acc[1] + 0.02 * noise.normal(), acc[2] + 0.02 * noise.normal());
        e.magnetometer(t, mag[0] + 0.3 * noise.normal(), mag[1] + 0.3 * noise.normal(), mag[2] + 0.3 * noise.normal());
        if (t >= 2000 && t % 100 === 0) headingsDeg.push(e.state.headingDeg); // the second before the tap, as the page keeps it
      }
      expect(e.state.axis).toBe(axis === 'top-edge' ? 'screen-up' : 'camera');
      const check = checkAgainstSun({ sun: sky.sun, axis, headingsDeg });
      if (!check.ok) throw new Error(check.message);
      console.log(
        `sun check (${axis}): the compass is off by ${(-check.offsetDeg).toFixed(2)}° ± ${check.uncertaintyDeg.toFixed(2)}° (truth 4°, aim error ${aimErrorDeg}°)`,
      );
      expect(Math.abs(check.offsetDeg - -4)).toBeLessThanOrEqual(check.uncertaintyDeg);
      // The stated uncertainty is the sighting's and the compass's, not a blanket: tight enough to be worth keeping.
      expect(check.uncertaintyDeg).toBeLessThan(axis === 'camera' ? 1.2 : 3);
    });
  }

  it('refuses a sun below the horizon, too low, or too high for the sighting, a compass with no heading or one that moved; averages across north', () => {
    const at = (altitudeDeg: number, axis: SightingAxis, heading: number | null = 100) =>
      checkAgainstSun({ sun: { azimuthDeg: 100, altitudeDeg }, axis, headingsDeg: Array(10).fill(heading) });
    expect(at(-5, 'top-edge')).toMatchObject({ ok: false, message: expect.stringMatching(/below the horizon/) });
    expect(at(1, 'camera')).toMatchObject({ ok: false, message: expect.stringMatching(/too low/) });
    expect(at(65, 'top-edge')).toMatchObject({ ok: false, message: expect.stringMatching(/camera/) });
    expect(at(65, 'camera').ok).toBe(true);
    expect(at(80, 'camera').ok).toBe(false);
    expect(at(30, 'top-edge', null)).toMatchObject({ ok: false, message: expect.stringMatching(/no heading/) });
    expect(checkAgainstSun({ sun: { azimuthDeg: 100, altitudeDeg: 30 }, axis: 'camera', headingsDeg: [90, 100, 110, 95, 105, 80, 120] })).toMatchObject({
      ok: false,
      message: expect.stringMatching(/still/),
    });
    // Across north: the mean of 359° and 1° is 0°, not 180°.
    const across = checkAgainstSun({ sun: { azimuthDeg: 2, altitudeDeg: 30 }, axis: 'camera', headingsDeg: [359, 1, 359, 1, 0, 0] });
    expect(across.ok && across.offsetDeg).toBeCloseTo(2, 6);
  });
});
