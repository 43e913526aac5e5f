import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { nodeMagneticModel } from '../../src/node/node-model';
import { createIdentityCalibration } from '../../src/core/calibration/model';
import { attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../../src/sim/scenario';

const model = nodeMagneticModel();
const WHEN = Date.UTC(2026, 5, 1);
const ESPOO = { lat: 60.2055, lon: 24.6559, altKm: 0.02 };

function fieldHere() {
  const f = model.fieldAt(ESPOO.lat, ESPOO.lon, ESPOO.altKm, WHEN);
  return { f, enu: worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt) };
}

function feedStill(e: CompassEngine, r: ReturnType<typeof attitude>, enu: [number, number, number], fromMs: number, toMs: number) {
  const { mag, acc } = readings(r, enu);
  for (let t = fromMs; t < toMs; t += 20) {
    e.accelerometer(t, acc[0], acc[1], acc[2]);
    e.magnetometer(t, mag[0], mag[1], mag[2]);
  }
}

describe('engine: a phone held still at a known place', () => {
  it('gives the true heading: magnetic plus the WMM declination', () => {
    const { f, enu } = fieldHere();
    const e = new CompassEngine({}, model);
    e.position(ESPOO.lat, ESPOO.lon, ESPOO.altKm, WHEN);
    const r = attitude(123, 8, -4);
    feedStill(e, r, enu, 0, 3000);
    const truth = trueHeadingOf(r, referenceDevice('screen-up', 0))!;
    expect(e.state.declinationDeg).toBeCloseTo(f.declinationDeg, 9);
    expect(e.state.declinationSource).toBe('wmm');
    expect(headingError(e.state.headingDeg, truth)).toBeLessThan(1e-6);
    expect(headingError(e.state.magneticHeadingDeg! + f.declinationDeg, truth)).toBeLessThan(1e-6);
    expect(e.state.axis).toBe('screen-up');
    expect(e.state.source).toBe('magnetometer');
    expect(e.state.disturbed).toBe(false);
    // Nothing calibrated yet: the stated ± is what an uncalibrated (OS-calibrated) field's residual
    // of 2 µT can do across Espoo's 15 µT horizontal field, asin(2/15) ≈ 7.7°, not a token figure.
    const h = f.horizontalIntensityUt;
    expect(e.state.accuracyDeg).toBeGreaterThanOrEqual((Math.asin(2 / h) * 180) / Math.PI);
    expect(e.state.accuracyDeg).toBeLessThan((2 * Math.asin(2 / h) * 180) / Math.PI);
  });

  it('without a position gives only the magnetic heading; a manual declination makes it true', () => {
    const { f, enu } = fieldHere();
    const e = new CompassEngine({}, model);
    const r = attitude(200, 0, 0);
    feedStill(e, r, enu, 0, 1000);
    expect(e.state.headingDeg).toBeNull();
    expect(e.state.declinationDeg).toBeNull();
    expect(e.state.magneticHeadingDeg).not.toBeNull();
    e.setManualDeclination(f.declinationDeg);
    expect(e.state.declinationSource).toBe('manual');
    expect(headingError(e.state.headingDeg, trueHeadingOf(r, [0, 1, 0])!)).toBeLessThan(1e-6);
  });

  it('held upright it shows the camera direction, and tipping past vertical does not flip it', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({}, model);
    e.position(ESPOO.lat, ESPOO.lon, ESPOO.altKm, WHEN);
    // Tip smoothly from 75° to 115° (screen facing a little downwards) over 4 s, camera at 40° true.
    for (let t = 0; t <= 4000; t += 10) {
      const r = attitude(40, 75 + (40 * t) / 4000, 0);
      const { mag, acc } = readings(r, enu);
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      if (t % 20 === 0) e.magnetometer(t, mag[0], mag[1], mag[2]);
      if (t > 200 && t % 20 === 0) {
        expect(e.state.axis).toBe('camera');
        // The gravity estimate lags a 10°/s tip by ~1.2°, which costs up to 2° here (dip 74°); a flip would cost 180°.
        expect(headingError(e.state.headingDeg, trueHeadingOf(r, [0, 0, -1])!)).toBeLessThan(3);
      }
    }
  });

  it('honours the screen angle', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({}, model);
    e.position(ESPOO.lat, ESPOO.lon, ESPOO.altKm, WHEN);
    e.screen(0, 90);
    const r = attitude(100, 3, 2);
    feedStill(e, r, enu, 0, 2000);
    expect(headingError(e.state.headingDeg, trueHeadingOf(r, referenceDevice('screen-up', 90))!)).toBeLessThan(1e-6);
  });
});

describe('engine: bad readings are skipped and said, never NaN, never thrown', () => {
  it('skips non-finite, zero, saturated and backwards readings with the reason', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({}, model);
    const r = attitude(10, 0, 0);
    feedStill(e, r, enu, 0, 1000);
    const good = e.state.headingDeg;
    expect(e.magnetometer(2000, NaN, 1, 1)).toBe(false);
    expect(e.state.diagnostics.lastSkip).toEqual({ stream: 'magnetometer', reason: 'non-finite' });
    expect(e.magnetometer(2000, 0, 0, 0)).toBe(false);
    expect(e.state.diagnostics.lastSkip?.reason).toBe('zero-vector');
    expect(e.magnetometer(2000, 5000, 0, 0)).toBe(false);
    expect(e.state.diagnostics.lastSkip?.reason).toBe('out-of-range');
    expect(e.magnetometer(10, 10, 10, 10)).toBe(false);
    expect(e.state.diagnostics.lastSkip?.reason).toBe('time-backwards');
    expect(e.accelerometer(2000, Infinity, 0, 0)).toBe(false);
    expect(e.screen(2000, 45)).toBe(false);
    expect(e.position(91, 0, 0, WHEN)).toBe(false);
    expect(e.state.diagnostics.skipped).toEqual({ magnetometer: 4, accelerometer: 1, gyroscope: 0, screen: 1, position: 1, orientation: 0 });
    expect(e.state.headingDeg).toBe(good);
  });

  it('has no heading before the accelerometer, nor with a stale one', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({}, model);
    const { mag, acc } = readings(attitude(0, 0, 0), enu);
    e.magnetometer(0, mag[0], mag[1], mag[2]);
    expect(e.state.magneticHeadingDeg).toBeNull();
    expect(e.state.noHeadingReason).toBe('no-accelerometer');
    e.accelerometer(10, acc[0], acc[1], acc[2]);
    e.magnetometer(20, mag[0], mag[1], mag[2]);
    expect(e.state.magneticHeadingDeg).not.toBeNull();
    e.magnetometer(5000, mag[0] + 0.01, mag[1], mag[2]); // a real sensor's reading differs a little
    expect(e.state.magneticHeadingDeg).toBeNull();
    expect(e.state.noHeadingReason).toBe('stale-accelerometer');
  });

  it('a frozen magnetometer (one value, bit for bit, for seconds) gives no heading, and the reason', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({}, model);
    const { mag, acc } = readings(attitude(30, 0, 0), enu);
    for (let t = 0; t <= 5000; t += 100) {
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      e.magnetometer(t, mag[0], mag[1], mag[2]);
    }
    expect(e.state.magneticHeadingDeg).toBeNull();
    expect(e.state.noHeadingReason).toBe('frozen-magnetometer');
    expect(e.state.diagnostics.lastSkip).toEqual({ stream: 'magnetometer', reason: 'frozen' });
    e.magnetometer(5100, mag[0] + 0.02, mag[1], mag[2]);
    expect(e.state.magneticHeadingDeg).not.toBeNull();
  });

  it('a clock that jumps back far (or one bogus reading far ahead) restarts the stream instead of starving it', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({}, model);
    const { mag, acc } = readings(attitude(30, 0, 0), enu);
    const feed = (t: number, k: number) => {
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      e.magnetometer(t, mag[0] + k * 1e-3, mag[1], mag[2]);
    };
    for (let k = 0; k < 20; k++) feed(1000 + k * 20, k);
    feed(1e9, 99); // a bogus timestamp far ahead
    for (let k = 0; k < 20; k++) feed(1500 + k * 20, k + 100);
    expect(e.state.diagnostics.clockResets).toBeGreaterThan(0);
    expect(e.state.magneticHeadingDeg).not.toBeNull();
    // A small step back is still a glitch, skipped.
    expect(e.magnetometer(1500, mag[0], mag[1], mag[2])).toBe(false);
    expect(e.state.diagnostics.lastSkip?.reason).toBe('time-backwards');
  });

  it('free fall and strong acceleration are not taken as gravity', () => {
    const { enu } = fieldHere();
    const e = new CompassEngine({ gyroFusion: false }, model);
    const { mag, acc } = readings(attitude(30, 0, 0), enu);
    for (let t = 0; t < 1000; t += 20) {
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      e.magnetometer(t, mag[0] + t * 1e-6, mag[1], mag[2]);
    }
    const before = e.state.magneticHeadingDeg!;
    // Dropped (0.1 g), then a shock sideways (3 g): the heading must not swing.
    for (let t = 1000; t < 1300; t += 20) {
      e.accelerometer(t, 0.1, 0.2, 0.5);
      e.magnetometer(t, mag[0] + t * 1e-6, mag[1], mag[2]);
    }
    for (let t = 1300; t < 1500; t += 20) {
      e.accelerometer(t, 29, 0, 9.8);
      e.magnetometer(t, mag[0] + t * 1e-6, mag[1], mag[2]);
    }
    expect(e.state.diagnostics.discounted.accelerometer).toBeGreaterThan(20);
    expect(Math.abs(((e.state.magneticHeadingDeg! - before + 540) % 360) - 180)).toBeLessThan(1);
  });

  it('random garbage never produces NaN or a throw', () => {
    const e = new CompassEngine({}, model);
    const vals = [NaN, Infinity, -Infinity, 0, -0, 1e308, -1e-308, 9.81, 40, -40, 1e3];
    let t = 0;
    for (let k = 0; k < 20000; k++) {
      const v = () => vals[(k * 7 + Math.floor(k / 3)) % vals.length] * ((k % 5) - 2);
      t += (k % 13) - 3;
      if (k % 2) e.accelerometer(t, v(), v() + 1, 9.8);
      else e.magnetometer(t, v(), 20, -40 + v());
      const s = e.state;
      for (const x of [s.headingDeg, s.magneticHeadingDeg, s.accuracyDeg]) {
        if (x !== null) {
          expect(Number.isFinite(x)).toBe(true);
        }
      }
      if (s.magneticHeadingDeg !== null) {
        expect(s.magneticHeadingDeg).toBeGreaterThanOrEqual(0);
        expect(s.magneticHeadingDeg).toBeLessThan(360);
      }
    }
  });
});

describe('engine: a calibration that arrives while readings flow', () => {
  it('is used at once: the step it makes in the measured field is not taken for interference', () => {
    // The phone's own hard iron (a known offset) and a stored calibration for it that the page
    // hands over a moment after the sensors start (IndexedDB is asynchronous).
    const { enu } = fieldHere();
    const offsetUt = [35, -20, 60];
    const e = new CompassEngine({ backgroundCalibration: false }, model);
    e.position(ESPOO.lat, ESPOO.lon, ESPOO.altKm, WHEN);
    const r = attitude(90, 0, 0);
    const { mag, acc } = readings(r, enu);
    const truth = trueHeadingOf(r, referenceDevice('screen-up', 0))!;
    let t = 0;
    const noise = rng(194);
    const feed = (ms: number, after: () => void = () => {}) => {
      for (const end = t + ms; t < end; t += 100) {
        e.accelerometer(t, acc[0], acc[1], acc[2]);
        // A real magnetometer's noise (bit-identical readings are taken as a frozen sensor).
        const n = () => 0.03 * noise.normal();
        e.magnetometer(t, mag[0] + offsetUt[0] + n(), mag[1] + offsetUt[1] + n(), mag[2] + offsetUt[2] + n());
        after();
      }
    };
    feed(300);
    expect(headingError(e.state.headingDeg, truth)).toBeGreaterThan(20); // uncalibrated: far off
    const cal = createIdentityCalibration();
    cal.offsetUt.set(offsetUt);
    cal.fieldStrengthUt = Math.hypot(...enu);
    cal.fitErrorPercent = 1;
    cal.quality = 'good';
    cal.solver = 4;
    e.setCalibration(cal);
    let disturbedReadings = 0;
    feed(1000);
    feed(3000, () => {
      if (e.state.disturbed) disturbedReadings++;
      expect(headingError(e.state.headingDeg, truth)).toBeLessThan(1);
    });
    expect(disturbedReadings).toBe(0);
    expect(e.state.accuracyDeg).toBeLessThan(5);
  });
});
