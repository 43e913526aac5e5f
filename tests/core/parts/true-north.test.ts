import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { updateCourse } from '../../../src/core/course';
import { decimalYearToEpochMs } from '../../../src/core/declination';
import type { EngineParts } from '../../../src/core/parts/parts';
import { refreshDeclination, refreshTrueHeading } from '../../../src/core/parts/true-north';
import { headingError } from '../../../src/sim/scenario';
import { partsWith, wmm2025 } from '../../helpers/engine-parts';

/** NOAA's published WMM2025 test values: year, altitude km, latitude, longitude, declination (two decimals). */
const noaaRows = readFileSync(fileURLToPath(new URL('../../../wmm/WMM2025_TestValues.txt', import.meta.url)), 'utf8')
  .split('\n')
  .filter((l) => l.trim() && !l.startsWith('#'))
  .map((l) => {
    const f = l.trim().split(/\s+/).map(Number);
    return { year: f[0], altKm: f[1], lat: f[2], lon: f[3], declinationDeg: f[4] };
  });

/** A compass that has measured this magnetic heading (what the paths leave in the state). */
function measured(p: EngineParts, magneticHeadingDeg: number, tMs = 0): void {
  p.state.tMs = tMs;
  p.state.magneticHeadingDeg = magneticHeadingDeg;
  p.state.source = 'magnetometer';
  p.reference.filterSource = 'magnetometer';
}

describe("true north: the magnetic heading turned by the place's declination", () => {
  it("adds NOAA's published declination at each of its test points", () => {
    expect(noaaRows.length).toBeGreaterThanOrEqual(12);
    const model = wmm2025();
    for (const row of noaaRows) {
      const p = partsWith({}, model);
      measured(p, 30);
      p.state.field = model.fieldAt(row.lat, row.lon, row.altKm, decimalYearToEpochMs(row.year));
      refreshDeclination(p);
      expect(p.state.declinationSource).toBe('wmm');
      // NOAA rounds to 0.01°: half of that, and the model's own rounding.
      expect(headingError(p.state.headingDeg, 30 + row.declinationDeg)).toBeLessThan(0.006);
    }
  });

  it('a declination set by hand wins over the model; cleared, the model is back', () => {
    const model = wmm2025();
    const p = partsWith({}, model);
    const row = noaaRows.find((r) => Math.abs(r.declinationDeg) > 10)!;
    measured(p, 350);
    p.state.field = model.fieldAt(row.lat, row.lon, row.altKm, decimalYearToEpochMs(row.year));
    p.trueNorth.manualDeclinationDeg = -12.5;
    refreshDeclination(p);
    expect(p.state.declinationSource).toBe('manual');
    expect(headingError(p.state.headingDeg, 337.5)).toBeLessThan(1e-9);
    p.trueNorth.manualDeclinationDeg = null;
    refreshDeclination(p);
    expect(headingError(p.state.headingDeg, 350 + row.declinationDeg)).toBeLessThan(0.006);
  });

  it('no declination known (no position, none set) means no true heading, not the magnetic one', () => {
    const p = partsWith();
    measured(p, 123);
    refreshDeclination(p);
    expect(p.state.declinationSource).toBe('none');
    expect(p.state.headingDeg).toBeNull();
    expect(headingError(p.state.headingDeg, 123)).toBe(Infinity);
  });

  it('in a vehicle a reliable GNSS course is shown instead of the compass, the magnetic heading from it', () => {
    const p = partsWith({ courseMode: 'vehicle' });
    p.trueNorth.manualDeclinationDeg = 8;
    measured(p, 10); // a compass in a steel box: 18° true, far from where the car is going
    // A car at 15 m/s heading 250° true, for longer than the course needs to be believed.
    for (let t = 0; t <= 5000; t += 1000) {
      updateCourse(p.course, t, 15, 250);
      measured(p, 10, t);
      refreshDeclination(p);
    }
    expect(p.state.source).toBe('gnss');
    expect(headingError(p.state.headingDeg, 250)).toBeLessThan(1e-9);
    expect(headingError(p.state.magneticHeadingDeg, 242)).toBeLessThan(1e-9);
    expect(p.state.accuracyDeg).not.toBeNull();
    // The car stops (a fix without speed, as the engine's course() hands it on): the course is no
    // longer reliable and the source is the compass again; its next reading is drawn.
    updateCourse(p.course, 6000, 0, NaN);
    p.state.tMs = 6000;
    refreshTrueHeading(p);
    expect(p.state.source).toBe('magnetometer');
    expect(p.state.gnssCourseDeg).toBeNull();
    measured(p, 10, 6100);
    refreshTrueHeading(p);
    expect(headingError(p.state.headingDeg, 18)).toBeLessThan(1e-9);
  });

  it('offered beside the compass, the course is reported with the difference, and the compass is kept', () => {
    const p = partsWith({ courseMode: 'offer' });
    p.trueNorth.manualDeclinationDeg = 0;
    for (let t = 0; t <= 4000; t += 1000) {
      updateCourse(p.course, t, 8, 350);
      measured(p, 20, t);
      refreshDeclination(p);
    }
    expect(p.state.source).toBe('magnetometer');
    expect(headingError(p.state.headingDeg, 20)).toBeLessThan(1e-9);
    expect(p.state.gnssCourseDeg).toBe(350);
    expect(p.state.courseDifferenceDeg).toBeCloseTo(30, 9); // 20° is 30° clockwise of 350°, across north
    // A walker (1.4 m/s) has no reliable course.
    const q = partsWith({ courseMode: 'vehicle' });
    q.trueNorth.manualDeclinationDeg = 0;
    for (let t = 0; t <= 6000; t += 1000) {
      updateCourse(q.course, t, 1.4, 90);
      measured(q, 20, t);
      refreshDeclination(q);
    }
    expect(q.state.source).toBe('magnetometer');
    expect(headingError(q.state.headingDeg, 20)).toBeLessThan(1e-9);
    expect(q.state.gnssCourseDeg).toBeNull();
  });
});
