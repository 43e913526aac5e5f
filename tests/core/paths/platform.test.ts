import { describe, expect, it } from 'vitest';
import { quaternionUpNorth } from '../../../src/core/orientation';
import type { EngineParts } from '../../../src/core/parts/parts';
import { platformAttitudeHeading, webkitHeading } from '../../../src/core/paths/platform';
import { type M3, attitude, bodyRate, headingError, quaternionOf, readings, referenceDevice, trueHeadingOf, worldField } from '../../../src/sim/scenario';
import { feedAccel, feedGyro, partsWith } from '../../helpers/engine-parts';

const EARTH = worldField(0, 60, 50);

/** The platform's attitude (AbsoluteOrientationSensor: device → ENU, magnetic north) for a phone in attitude `r`, through the path. */
function platformReading(p: EngineParts, tMs: number, r: M3): boolean {
  const q = quaternionOf(r);
  expect(quaternionUpNorth(p.scratch.upDevice, p.scratch.northDevice, q[0], q[1], q[2], q[3])).toBe(true);
  return platformAttitudeHeading(p, tMs, 'absolute-orientation');
}

const topOf = (r: M3) => trueHeadingOf(r, referenceDevice('screen-up', 0))!;

describe("platform path: the operating system's own attitude or compass", () => {
  it("without a gyroscope the platform's heading is drawn, and no accuracy is claimed (the OS does not tell its error)", () => {
    const p = partsWith({ gyroFusion: false });
    const r = attitude(215, 20, -10);
    for (let t = 0; t <= 1000; t += 50) expect(platformReading(p, t, r)).toBe(true);
    expect(p.state.source).toBe('absolute-orientation');
    expect(headingError(p.state.magneticHeadingDeg, topOf(r))).toBeLessThan(1e-6);
    expect(p.state.accuracyDeg).toBeNull();
    expect(p.state.fused).toBe(false);
    expect(p.state.disturbed).toBe(false);
  });

  it('with a gyroscope, the heading of a phone turning in the hand follows the truth within 2°, with an accuracy', () => {
    const p = partsWith();
    const rAt = (tS: number) => attitude(30 + 50 * tS, 25 * Math.sin(1.1 * tS), 10 * Math.sin(0.7 * tS));
    let worst = 0,
      n = 0;
    for (let t = 0; t <= 6000; t += 10) {
      const r = rAt(t / 1000);
      feedAccel(p, t, readings(r, EARTH).acc);
      feedGyro(p, t, bodyRate(rAt, t / 1000, 0.001));
      if (t % 50 !== 0) continue; // the OS's attitude at 20 Hz
      const ok = platformReading(p, t, r);
      if (t < 500) continue;
      n++;
      worst = Math.max(worst, headingError(ok ? p.state.magneticHeadingDeg : null, topOf(r)));
    }
    expect(n).toBeGreaterThan(100);
    expect(worst).toBeLessThan(2);
    expect(p.state.fused).toBe(true);
    expect(p.state.accuracyDeg).toBeGreaterThan(0);
  });

  it('a platform heading that swings 40° while the gyroscope says the phone is still is flagged and kept out', () => {
    const p = partsWith();
    const r = attitude(80, 10, 0);
    let flagged = 0,
      worst = 0,
      n = 0;
    for (let t = 0; t <= 10_000; t += 10) {
      feedAccel(p, t, readings(r, EARTH).acc);
      feedGyro(p, t, [0, 0, 0]);
      if (t % 50 !== 0) continue;
      // From 6 s to 8 s the OS's own fusion is bent by a magnet: its heading says 40° more.
      const bent = t >= 6000 && t < 8000;
      const ok = platformReading(p, t, bent ? attitude(120, 10, 0) : r);
      if (bent && t >= 6050) {
        // Kept out from its first reading; flagged once the disagreement has lasted half a second.
        if (t >= 6500) {
          n++;
          if (p.state.disturbed) flagged++;
        }
        worst = Math.max(worst, headingError(ok ? p.state.magneticHeadingDeg : null, topOf(r)));
      }
    }
    expect(n).toBeGreaterThan(25);
    expect(flagged).toBe(n);
    expect(p.state.disturbed).toBe(false); // over, two seconds after it went
    expect(headingError(p.state.magneticHeadingDeg, topOf(r))).toBeLessThan(1);
    expect(worst).toBeLessThan(2);
  });

  it("iOS: webkitCompassAccuracy < 0 (iOS's compass not calibrated) gives no heading, with reason os-uncalibrated", () => {
    const p = partsWith();
    expect(webkitHeading(p, 0, 123, 25, NaN, NaN)).toBe(true);
    expect(webkitHeading(p, 50, 123, -1, NaN, NaN)).toBe(false);
    expect(p.state.magneticHeadingDeg).toBeNull();
    expect(p.state.headingDeg).toBeNull();
    expect(p.state.noHeadingReason).toBe('os-uncalibrated');
    expect(headingError(p.state.magneticHeadingDeg, 123)).toBe(Infinity);
    // An accuracy that is no number at all is no calibration either.
    expect(webkitHeading(p, 100, 123, NaN, NaN, NaN)).toBe(false);
    expect(p.state.noHeadingReason).toBe('os-uncalibrated');
  });

  it("iOS without a gyroscope: the top edge's heading turned by the screen angle, with iOS's own ±", () => {
    const p = partsWith({ gyroFusion: false });
    p.state.screenAngleDeg = 90; // landscape: the screen's top is the device's side edge, 90° clockwise of its top
    for (let t = 0; t <= 1000; t += 50) webkitHeading(p, t, 300, 15, NaN, NaN);
    expect(headingError(p.state.magneticHeadingDeg, 30)).toBeLessThan(1e-6);
    expect(p.state.accuracyDeg).toBe(15);
    expect(p.state.source).toBe('webkit');
  });

  it("iOS with a gyroscope: the compass heading with the event's tilt is a measurement of the fused attitude", () => {
    const p = partsWith();
    // Flat (beta = gamma = 0), turning at 30°/s: webkitCompassHeading is the top edge's magnetic heading.
    const rAt = (tS: number) => attitude(340 + 30 * tS, 0, 0);
    let worst = 0,
      n = 0;
    for (let t = 0; t <= 5000; t += 10) {
      const r = rAt(t / 1000);
      feedAccel(p, t, readings(r, EARTH).acc);
      feedGyro(p, t, bodyRate(rAt, t / 1000, 0.001));
      if (t % 50 !== 0) continue;
      const ok = webkitHeading(p, t, topOf(r), 10, 0, 0);
      if (t < 500) continue;
      n++;
      worst = Math.max(worst, headingError(ok ? p.state.magneticHeadingDeg : null, topOf(r)));
    }
    expect(n).toBeGreaterThan(80);
    expect(worst).toBeLessThan(2);
    expect(p.state.fused).toBe(true);
    expect(p.state.accuracyDeg).not.toBeNull();
  });
});
