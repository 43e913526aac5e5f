/**
 * Navigation arithmetic against published values: GeographicLib's geodesic test set, the Defense
 * Mapping Agency's UTM convergence examples (TM 8358.2, 1989), the mil and grad definitions, and
 * published grid references of a known landmark.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { geodesicLeg } from '../../src/nav/geodesic';
import { gridConvergenceDeg, utmAt } from '../../src/nav/grid';
import { ANGLE_UNITS, backBearingDeg, formatAngle, formatBearing, fromNorth, fromUnit, inNorth, toUnit } from '../../src/nav/units';

const geod = JSON.parse(readFileSync(new URL('./geographiclib/geodtest-rows.json', import.meta.url), 'utf8')) as { rows: number[][] };
const angleDiff = (a: number, b: number) => Math.abs(((((a - b) % 360) + 540) % 360) - 180);

describe('geodesic bearing and distance (WGS84)', () => {
  it("matches every row of GeographicLib's published test set: distance within 1 mm, both bearings within 1e-8°", () => {
    expect(geod.rows.length).toBe(20);
    for (const [lat1, lon1, azi1, lat2, lon2, azi2, s12] of geod.rows) {
      const leg = geodesicLeg(lat1, lon1, lat2, lon2);
      expect(Math.abs(leg.distanceM - s12)).toBeLessThan(1e-3);
      expect(angleDiff(leg.initialBearingDeg, azi1)).toBeLessThan(1e-8);
      expect(angleDiff(leg.finalBearingDeg, azi2)).toBeLessThan(1e-8);
    }
  });

  it("a short leg due east at the equator is east, and its length is the equator's arc (a = 6378137 m)", () => {
    const leg = geodesicLeg(0, 10, 0, 10.01);
    expect(leg.initialBearingDeg).toBeCloseTo(90, 9);
    expect(leg.distanceM).toBeCloseTo((6378137 * 0.01 * Math.PI) / 180, 3);
  });
});

describe('UTM grid convergence', () => {
  // DMA TM 8358.2 examples (International ellipsoid; the ellipsoid changes γ by far less than 0.01″ here).
  const dms = (d: number, m: number, s: number) => Math.sign(d || m || s) * (Math.abs(d) + Math.abs(m) / 60 + Math.abs(s) / 3600);
  it('matches the published examples to 0.05″: 0 on a central meridian, −1°30′03.76″ at 30°N 102°E, −2°46′15.31″ at 72°04′32.110″N 113°54′43.321″W', () => {
    expect(Math.abs(gridConvergenceDeg(73, 45)!)).toBeLessThan(1e-9);
    expect(Math.abs(gridConvergenceDeg(30, 102)! - -dms(1, 30, 3.76)) * 3600).toBeLessThan(0.05);
    expect(Math.abs(gridConvergenceDeg(dms(72, 4, 32.11), -dms(113, 54, 43.321))! - -dms(2, 46, 15.31)) * 3600).toBeLessThan(0.05);
  });

  it('is what the grid itself shows: a step due north along the meridian has a grid bearing of minus the convergence', () => {
    for (const [lat, lon] of [
      [60.17, 24.94],
      [-33.9, 18.4],
      [47.6, -122.3],
      [78.2, 15.6],
    ]) {
      const a = utmAt(lat, lon)!,
        b = utmAt(lat + 1e-4, lon)!;
      expect(b.zone).toBe(a.zone);
      const gridBearing = (Math.atan2(b.eastingM - a.eastingM, b.northingM - a.northingM) * 180) / Math.PI;
      expect(angleDiff(gridBearing, -a.convergenceDeg)).toBeLessThan(1e-3);
    }
  });

  it("has no grid beyond UTM's latitudes (80°S to 84°N): null, never a number", () => {
    expect(gridConvergenceDeg(85, 0)).toBeNull();
    expect(gridConvergenceDeg(-81, 0)).toBeNull();
  });

  it("gives the Eiffel Tower's published references: 31 N 448251 5411932, MGRS 31U DQ 48251 11932", () => {
    const u = utmAt(48.8582, 2.2945)!;
    expect(u.zone).toBe(31);
    expect(u.hemisphere).toBe('N');
    expect(Math.abs(u.eastingM - 448251)).toBeLessThan(2);
    expect(Math.abs(u.northingM - 5411932)).toBeLessThan(2);
    expect(u.mgrs.replace(/\s/g, '').slice(0, 5)).toBe('31UDQ');
  });
});

describe('bearings people use', () => {
  it('mils, streck and grads by their definitions: a right angle is 1600 NATO mils, 1500 of the 6000 mil, 1575 streck, 100 gon', () => {
    expect(toUnit(90, 'mil-nato')).toBeCloseTo(1600, 9);
    expect(toUnit(90, 'mil-6000')).toBeCloseTo(1500, 9);
    expect(toUnit(90, 'mil-6300')).toBeCloseTo(1575, 9);
    expect(toUnit(90, 'grad')).toBeCloseTo(100, 9);
    expect(toUnit(1, 'mil-nato')).toBeCloseTo(17.7778, 4);
    for (const u of Object.keys(ANGLE_UNITS) as Array<keyof typeof ANGLE_UNITS>) expect(fromUnit(toUnit(123.4, u), u)).toBeCloseTo(123.4, 9);
  });

  it('rounds as a reader expects: 359.8° is 0°, not 360°; 6399.9 mil is 0 mil; the north is named', () => {
    expect(formatAngle(359.8, 'deg')).toBe('0°');
    expect(formatAngle(fromUnit(6399.9, 'mil-nato'), 'mil-nato')).toBe('0 mil');
    expect(formatBearing(120, 'mil-nato', 'grid')).toBe('2133 mil G');
  });

  it('back bearings and norths: 30° T back is 210° T; with 10° E declination 30° T is 20° M; with +2° convergence it is 28° G', () => {
    expect(backBearingDeg(30)).toBe(210);
    expect(backBearingDeg(200)).toBe(20);
    expect(inNorth(30, 'magnetic', 10, 2)).toBeCloseTo(20, 9);
    expect(inNorth(30, 'grid', 10, 2)).toBeCloseTo(28, 9);
    expect(inNorth(30, 'grid', 10, null)).toBeNull();
    expect(fromNorth(inNorth(5, 'magnetic', 12, null)!, 'magnetic', 12, null)).toBeCloseTo(5, 9);
  });
});
