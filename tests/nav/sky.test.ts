/**
 * The sun and the moon against Meeus, Astronomical Algorithms (2nd ed.), an independent ephemeris
 * with worked examples: the sun's apparent place (Example 25.a), the moon's (47.a), and the
 * equatorial → horizontal transformation (13.b). Together they fix the sun's azimuth and altitude.
 */
import { Body, Equator, EquatorFromVector, GeoVector, Horizon, Observer, RotateVector, Rotation_EQJ_EQD, MakeTime } from 'astronomy-engine';
import { describe, expect, it } from 'vitest';
import { skyAt } from '../../src/nav/sky';

const hms = (h: number, m: number, s: number) => (h + m / 60 + s / 3600) * 15;
const dms = (d: number, m: number, s: number) => Math.sign(d || m || s) * (Math.abs(d) + m / 60 + s / 3600);
const angleDiff = (a: number, b: number) => Math.abs(((((a - b) % 360) + 540) % 360) - 180);

describe('sky positions against Meeus', () => {
  it('the sun on 1992 October 13.0 TD (Example 25.a): α 13h13m31.4s, δ −7°47′06″, within 0.005°', () => {
    // 0h TD is 23:59:01 UT the day before (ΔT ≈ 59 s in 1992); the Sun moves 0.0007° a minute.
    const when = new Date(Date.UTC(1992, 9, 12, 23, 59, 1));
    const eq = Equator(Body.Sun, when, new Observer(0, 0, 0), true, true);
    expect(angleDiff(eq.ra * 15, hms(13, 13, 31.4))).toBeLessThan(0.005);
    expect(Math.abs(eq.dec - dms(-7, 47, 6))).toBeLessThan(0.005);
  });

  it('the moon on 1992 April 12.0 TD (Example 47.a, geocentric): α 134.688470°, δ 13.768368°, within 0.01°', () => {
    const time = MakeTime(new Date(Date.UTC(1992, 3, 11, 23, 59, 1)));
    const eq = EquatorFromVector(RotateVector(Rotation_EQJ_EQD(time), GeoVector(Body.Moon, time, true)));
    expect(angleDiff(eq.ra * 15, 134.68847)).toBeLessThan(0.01);
    expect(Math.abs(eq.dec - 13.768368)).toBeLessThan(0.01);
  });

  it('the horizontal transformation (Example 13.b: Venus from Washington, 1987 April 10 19:21 UT): azimuth 248.0337°, altitude 15.1249°, within 0.005°', () => {
    const obs = new Observer(dms(38, 55, 17), -dms(77, 3, 56), 0);
    const h = Horizon(new Date(Date.UTC(1987, 3, 10, 19, 21, 0)), obs, hms(23, 9, 16.641) / 15, dms(-6, 43, 11.61));
    // Meeus measures azimuth from the south, westward: 68.0337° is 248.0337° from north.
    expect(angleDiff(h.azimuth, 68.0337 + 180)).toBeLessThan(0.005);
    expect(Math.abs(h.altitude - 15.1249)).toBeLessThan(0.005);
  });

  it("the app's sky: the sun due south near its highest at local noon, and below the horizon at midnight", () => {
    // Greenwich at the June solstice: the sun culminates near 12:02 UT at 90 − 51.48 + 23.44 ≈ 61.96°.
    const noon = skyAt(Date.UTC(2026, 5, 21, 12, 2), 51.4769, 0);
    expect(angleDiff(noon.sun.azimuthDeg, 180)).toBeLessThan(1);
    expect(Math.abs(noon.sun.altitudeDeg - 61.96)).toBeLessThan(0.1);
    expect(skyAt(Date.UTC(2026, 5, 21, 0, 2), 51.4769, 0).sun.altitudeDeg).toBeLessThan(0);
    const moon = skyAt(Date.UTC(2026, 5, 21, 12, 2), 51.4769, 0).moon;
    expect(moon.illuminatedFraction).toBeGreaterThanOrEqual(0);
    expect(moon.illuminatedFraction).toBeLessThanOrEqual(1);
  });
});
