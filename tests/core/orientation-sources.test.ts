/**
 * The operating system's own compasses: AbsoluteOrientationSensor's quaternion,
 * `deviceorientationabsolute` angles and iOS's `webkitCompassHeading`, each from a physical
 * attitude with a known answer, through the same engine (axis choice, screen angle,
 * declination) as raw readings.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { nodeMagneticModel } from '../../src/node/node-model';
import { type M3, attitude, headingError, quaternionOf as matrixToQuaternion, referenceDevice, trueHeadingOf } from '../../src/sim/scenario';

const model = nodeMagneticModel();
const WHEN = Date.UTC(2026, 5, 1);
const rad = (d: number) => (d * Math.PI) / 180;

const mul = (a: M3, b: M3): M3 => {
  const o = new Array(9).fill(0) as M3;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) o[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return o;
};
/** The W3C DeviceOrientation rotation, as the spec writes it: R = Rz(alpha) · Rx(beta) · Ry(gamma). */
function deviceOrientationMatrix(alpha: number, beta: number, gamma: number): M3 {
  const [ca, sa, cb, sb, cg, sg] = [
    Math.cos(rad(alpha)),
    Math.sin(rad(alpha)),
    Math.cos(rad(beta)),
    Math.sin(rad(beta)),
    Math.cos(rad(gamma)),
    Math.sin(rad(gamma)),
  ];
  const rz: M3 = [ca, -sa, 0, sa, ca, 0, 0, 0, 1];
  const rx: M3 = [1, 0, 0, 0, cb, -sb, 0, sb, cb];
  const ry: M3 = [cg, 0, sg, 0, 1, 0, -sg, 0, cg];
  return mul(rz, mul(rx, ry));
}

describe('AbsoluteOrientationSensor (quaternion, magnetic north)', () => {
  it("Chromium's flat-device quaternion (0, 0, sin(−h/2), cos(−h/2)) reads h (checked in the browser)", () => {
    for (const h of [0, 45, 100, 181, 300]) {
      const e = new CompassEngine();
      e.orientationQuaternion(0, 0, 0, Math.sin(rad(-h) / 2), Math.cos(rad(-h) / 2), 'absolute-orientation');
      expect(headingError(e.state.magneticHeadingDeg, h)).toBeLessThan(1e-9);
      expect(e.state.source).toBe('absolute-orientation');
    }
  });

  it('any attitude: the heading of screen-up when nearer flat, of the camera when upright, at every screen angle', () => {
    for (const angle of [0, 90, 180, 270] as const) {
      for (const [yaw, pitch, roll] of [
        [30, 10, -5],
        [200, -20, 25],
        [310, 80, 3],
        [75, 95, -2],
        [140, 60, 10],
      ]) {
        const r = attitude(yaw, pitch, roll); // here ENU's north is magnetic north
        const q = matrixToQuaternion(r);
        const e = new CompassEngine();
        e.screen(0, angle);
        e.orientationQuaternion(1, q[0], q[1], q[2], q[3], 'absolute-orientation');
        const tilt = (Math.acos(Math.max(-1, Math.min(1, r[8]))) * 180) / Math.PI;
        const axis = Math.abs(90 - tilt) < 45 ? 'camera' : 'screen-up';
        expect(e.state.axis).toBe(axis);
        const truth = trueHeadingOf(r, referenceDevice(axis, angle))!;
        expect(headingError(e.state.magneticHeadingDeg, truth)).toBeLessThan(1e-6);
        expect(e.state.accuracyDeg).toBeNull(); // the OS does not say, so neither do we
      }
    }
  });

  it('adds the declination at the position: true = magnetic + declination', () => {
    const e = new CompassEngine({}, model);
    e.position(-33.9249, 18.4241, 0, WHEN);
    const decl = model.fieldAt(-33.9249, 18.4241, 0, WHEN).declinationDeg;
    const q = matrixToQuaternion(attitude(10, 5, 5));
    e.orientationQuaternion(0, q[0], q[1], q[2], q[3], 'absolute-orientation');
    expect(headingError(e.state.headingDeg, e.state.magneticHeadingDeg! + decl)).toBeLessThan(1e-9);
    expect(decl).toBeLessThan(-20); // Cape Town: about 26° west, so the check is not vacuous
  });

  it('skips a quaternion that is not a rotation, and keeps the last heading', () => {
    const e = new CompassEngine();
    e.orientationQuaternion(0, 0, 0, 0, 1, 'absolute-orientation');
    for (const bad of [
      [NaN, 0, 0, 1],
      [0, 0, 0, 0],
      [0, 0, 0, 3],
      [Infinity, 0, 0, 1],
    ]) {
      expect(e.orientationQuaternion(10, bad[0], bad[1], bad[2], bad[3], 'absolute-orientation')).toBe(false);
    }
    expect(e.state.diagnostics.skipped.orientation).toBe(4);
    expect(e.state.magneticHeadingDeg).toBeCloseTo(0, 9);
  });
});

describe('deviceorientationabsolute (alpha, beta, gamma)', () => {
  it('alpha 315 flat reads 45° (the value Chromium fired for a 45° heading)', () => {
    const e = new CompassEngine();
    e.orientationAngles(0, 315, 0, 0);
    expect(e.state.magneticHeadingDeg).toBeCloseTo(45, 9);
    expect(e.state.source).toBe('deviceorientationabsolute');
  });

  it("matches the spec's rotation matrix for tilted and upright attitudes", () => {
    for (const [alpha, beta, gamma] of [
      [10, 20, -30],
      [250, -15, 40],
      [123, 85, 5],
      [300, 100, -10],
      [45, 170, 20],
    ]) {
      const r = deviceOrientationMatrix(alpha, beta, gamma);
      const e = new CompassEngine();
      e.orientationAngles(0, alpha, beta, gamma);
      const truth = trueHeadingOf(r, referenceDevice(e.state.axis, 0))!;
      expect(headingError(e.state.magneticHeadingDeg, truth)).toBeLessThan(1e-6);
    }
  });

  it('the event with nulls a sensorless desktop fires gives no heading and no NaN', () => {
    const e = new CompassEngine();
    expect(e.orientationAngles(0, NaN, NaN, NaN)).toBe(false);
    expect(e.state.magneticHeadingDeg).toBeNull();
    expect(e.state.source).toBe('none');
  });
});

describe('iOS webkitCompassHeading', () => {
  it('is the heading of the top edge: in landscape the screen top is that plus the screen angle', () => {
    const e = new CompassEngine();
    e.compassHeading(0, 100, 5);
    expect(e.state.magneticHeadingDeg).toBeCloseTo(100, 9);
    expect(e.state.accuracyDeg).toBe(5);
    const l = new CompassEngine();
    l.screen(0, 90);
    l.compassHeading(0, 300, 10);
    expect(l.state.magneticHeadingDeg).toBeCloseTo(30, 9);
  });

  it('a negative accuracy means iOS is not calibrated: no heading, and the reason', () => {
    const e = new CompassEngine();
    e.compassHeading(0, 100, 5);
    e.compassHeading(50, 100, -1);
    expect(e.state.magneticHeadingDeg).toBeNull();
    expect(e.state.noHeadingReason).toBe('os-uncalibrated');
    e.compassHeading(100, 120, 8);
    expect(e.state.magneticHeadingDeg).toBeCloseTo(120, 9);
  });
});
