import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { defaultEngineSettings } from '../../src/core/engine-settings';
import { type M3, attitude, headingError, readings, referenceDevice, trueHeadingOf, worldField } from '../../src/sim/scenario';

/** A place with a weak horizontal field (dip 74°, 52 µT: 14.3 µT across), no declination. */
const DIP_DEG = 74,
  STRENGTH_UT = 52;
const EARTH = worldField(0, DIP_DEG, STRENGTH_UT);
const H_UT = STRENGTH_UT * Math.cos((DIP_DEG * Math.PI) / 180);

/**
 * A still phone in attitude `r`: accelerometer and gyroscope (when `gyro`) at 50 Hz, the field at 10 Hz.
 * Noise-free, so kept under the 3 s after which a magnetometer repeating itself exactly counts as frozen.
 */
function hold(e: CompassEngine, r: M3, fromMs: number, toMs: number, gyro = true): void {
  const { mag, acc } = readings(r, EARTH);
  for (let t = fromMs; t <= toMs; t += 20) {
    e.accelerometer(t, acc[0], acc[1], acc[2]);
    if (gyro) e.gyroscope(t, 0, 0, 0);
    if (t % 100 === 0) e.magnetometer(t, mag[0], mag[1], mag[2]);
  }
}

describe("engine settings: the host's choices and every group merged over its defaults", () => {
  it('one host choice set leaves the others at their defaults: the gyroscope fused, background calibration on, the axis chosen from the tilt', () => {
    const e = new CompassEngine({ courseMode: 'vehicle' });
    e.setManualDeclination(0);
    const upright = attitude(40, 90, 0);
    hold(e, upright, 0, 2000);
    expect(e.state.fused).toBe(true);
    expect(e.calibrator).not.toBeNull();
    expect(e.state.axis).toBe('camera');
    expect(headingError(e.state.headingDeg, trueHeadingOf(upright, referenceDevice('camera', 0))!)).toBeLessThan(1);
  });

  it('heading.maxAccuracyDeg alone: a heading whose ± is wider is not drawn, and the rest of the group (verticalShare) still decides the reason', () => {
    // Uncalibrated, the 2 µT residual across 14.3 µT is worth about 8°: more than the 5° set here.
    expect((Math.asin(2 / H_UT) * 180) / Math.PI).toBeGreaterThan(5);
    const strict = new CompassEngine({ heading: { maxAccuracyDeg: 5 } });
    const plain = new CompassEngine();
    for (const e of [strict, plain]) {
      e.setManualDeclination(0);
      hold(e, attitude(200, 0, 0), 0, 2500);
    }
    expect(plain.state.fused).toBe(true);
    expect(headingError(plain.state.headingDeg, 200)).toBeLessThan(1);
    expect(plain.state.accuracyDeg).toBeGreaterThan(5);
    expect(strict.state.headingDeg).toBeNull();
    // A flat phone's screen top is level (share 1, above the default 0.3): the field is blamed, not the axis.
    expect(strict.state.noHeadingReason).toBe('disturbed-field');
  });

  it('ages.maxGyroAgeMs alone leaves maxGravityAgeMs at its second: a field reading 0.5 s after the accelerometer is used, 1.5 s after is not', () => {
    const e = new CompassEngine({ ages: { maxGyroAgeMs: 100 } });
    e.setManualDeclination(0);
    const r = attitude(75, 0, 0);
    hold(e, r, 0, 1000, false);
    const { mag } = readings(r, EARTH);
    expect(e.magnetometer(1500, mag[0], mag[1], mag[2])).toBe(true);
    expect(headingError(e.state.headingDeg, 75)).toBeLessThan(1);
    expect(e.magnetometer(2500, mag[0], mag[1], mag[2])).toBe(false);
    expect(e.state.noHeadingReason).toBe('stale-accelerometer');
  });

  it('course.minSpeedMps alone: a bicycle at 3 m/s has a course, after the default 3 s hold and not before', () => {
    const e = new CompassEngine({ course: { minSpeedMps: 2 }, courseMode: 'vehicle' });
    e.setManualDeclination(0);
    const r = attitude(10, 0, 0);
    hold(e, r, 0, 1000, false);
    for (let t = 0; t <= 2000; t += 1000) e.course(t, 3, 250);
    expect(e.state.gnssCourseDeg).toBeNull(); // held 2 s
    for (let t = 3000; t <= 3500; t += 500) e.course(t, 3, 250);
    expect(e.state.gnssCourseDeg).toBe(250);
    expect(e.state.source).toBe('gnss');
    const plain = new CompassEngine({ courseMode: 'vehicle' });
    for (let t = 0; t <= 4000; t += 1000) plain.course(t, 3, 250);
    expect(plain.state.gnssCourseDeg).toBeNull(); // 3 m/s is below the default 5
  });

  it("one engine's settings are its own: the defaults are not changed for the next engine", () => {
    const before = JSON.stringify(defaultEngineSettings);
    const strict = new CompassEngine({ heading: { maxAccuracyDeg: 1 }, ages: { maxGravityAgeMs: 1 } });
    expect(strict.settings.heading.maxAccuracyDeg).toBe(1);
    expect(JSON.stringify(defaultEngineSettings)).toBe(before);
    const next = new CompassEngine();
    next.setManualDeclination(0);
    hold(next, attitude(300, 0, 0), 0, 2500);
    expect(headingError(next.state.headingDeg, 300)).toBeLessThan(1);
  });
});
