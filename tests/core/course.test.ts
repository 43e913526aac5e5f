/**
 * The GNSS course in a car: the compass inside is wrong (the car's steel bends the field), the
 * receiver's course is right once moving fast; offered, or shown in vehicle mode, with the
 * difference; never taken from a slow walk or a stale fix.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { nodeMagneticModel } from '../../src/node/node-model';
import { attitude, headingError, readings, worldField } from '../../src/sim/scenario';

const model = nodeMagneticModel();
const WHEN = Date.UTC(2026, 5, 1);
const f = model.fieldAt(48.14, 11.58, 0, WHEN);
const FIELD = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);

/** Driving due east (true 90°) at `speedMps`; the phone in a holder, its field bent by the car. */
function drive(mode: 'offer' | 'vehicle', speedMps: number, seconds = 10) {
  const e = new CompassEngine({ backgroundCalibration: false, courseMode: mode }, model);
  e.position(48.14, 11.58, 0, WHEN);
  const att = attitude(90, 5, 0);
  const { mag, acc } = readings(att, FIELD);
  const car = [6, -4, 3]; // µT the car adds in the device frame: small enough to pass the gates
  for (let k = 0; k <= seconds * 50; k++) {
    const t = 1000 + k * 20;
    e.accelerometer(t, acc[0], acc[1], acc[2]);
    e.magnetometer(t, mag[0] + car[0] + (k % 2) * 0.01, mag[1] + car[1], mag[2] + car[2]); // a real sensor's noise
    if (k % 50 === 0) e.course(t, speedMps, 90);
  }
  return e.state;
}

describe('GNSS course', () => {
  it('offered at speed: the compass stays on screen, the course and the difference are given', () => {
    const s = drive('offer', 15);
    expect(s.source).toBe('magnetometer');
    expect(s.gnssCourseDeg).toBe(90);
    expect(s.gnssSpeedMps).toBe(15);
    expect(headingError(s.headingDeg, 90 + s.courseDifferenceDeg!)).toBeLessThan(1e-6);
    expect(Math.abs(s.courseDifferenceDeg!)).toBeGreaterThan(3); // the car bends the compass
  });

  it('vehicle mode at speed: the course is the heading, source gnss, with its own accuracy', () => {
    const s = drive('vehicle', 15);
    expect(s.source).toBe('gnss');
    expect(s.headingDeg).toBe(90);
    expect(headingError(s.magneticHeadingDeg, 90 - f.declinationDeg)).toBeLessThan(1e-9);
    expect(s.accuracyDeg!).toBeLessThan(5);
  });

  it('walking pace, or only just moving off: no course', () => {
    expect(drive('vehicle', 1.4).source).toBe('magnetometer');
    expect(drive('vehicle', 1.4).gnssCourseDeg).toBeNull();
    // Fast, but for less than the 3 s the course must hold.
    expect(drive('vehicle', 15, 2).source).toBe('magnetometer');
  });

  it('a stale course (fixes stop coming) hands back to the compass', () => {
    const e = new CompassEngine({ backgroundCalibration: false, courseMode: 'vehicle' }, model);
    e.position(48.14, 11.58, 0, WHEN);
    const { mag, acc } = readings(attitude(90, 5, 0), FIELD);
    for (let k = 0; k <= 500; k++) {
      const t = 1000 + k * 20;
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      e.magnetometer(t, mag[0] + (k % 2) * 0.01, mag[1], mag[2]);
      if (k % 50 === 0 && k <= 250) e.course(t, 15, 90);
    }
    expect(e.state.source).toBe('magnetometer');
    expect(e.state.gnssCourseDeg).toBeNull();
  });
});
