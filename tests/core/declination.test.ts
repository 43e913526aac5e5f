import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { DeclinationInputError, decimalYear, decimalYearToEpochMs } from '../../src/core/declination';
import { parseCof, WmmParseError } from '../../src/core/wmm-coefficients';
import { nodeMagneticModel } from '../../src/node/node-model';

const model = nodeMagneticModel();

// NOAA/NCEI's 100 high-precision WMM2025 test points (wmm/WMM2025_TestValues.txt):
// decimal year, height (km, WGS-84 ellipsoid), lat, lon, D, I (deg, 2 decimals), H, X, Y, Z, F (nT, 6 decimals).
const rows = readFileSync(new URL('../../wmm/WMM2025_TestValues.txt', import.meta.url), 'utf8')
  .split('\n')
  .filter((l) => l.trim() && !l.startsWith('#'))
  .map((l) => l.trim().split(/\s+/).map(Number));

describe('WMM2025 against NOAA test values', () => {
  it('has all 100 rows', () => expect(rows.length).toBe(100));

  it.each(rows.map((r, i) => [i, r] as const))('row %i within the precision the file gives', (_i, r) => {
    const [year, altKm, lat, lon, D, I, H, X, Y, Z, F] = r;
    const p = model.fieldAt(lat, lon, altKm, decimalYearToEpochMs(year));
    expect(p.model).toBe('WMM2025');
    expect(p.outOfRange).toBe(false);
    // Angles are printed to 0.01°: agree to half a unit in the last place.
    expect(Math.abs(p.declinationDeg - D)).toBeLessThanOrEqual(0.005 + 1e-9);
    expect(Math.abs(p.inclinationDeg - I)).toBeLessThanOrEqual(0.005 + 1e-9);
    // Intensities are printed to 1e-6 nT; the model's arithmetic agrees to far better than 0.01 nT.
    for (const [got, want] of [
      [p.horizontalIntensityNt, H],
      [p.northNt, X],
      [p.eastNt, Y],
      [p.downNt, Z],
      [p.totalIntensityNt, F],
    ]) {
      expect(Math.abs(got - want)).toBeLessThan(0.01);
    }
  });

  it("the WMM2025 report's 12-point table agrees to its printed precision (0.1 nT, 0.01°)", () => {
    const table = readFileSync(new URL('../../wmm/WMM2025_TEST_VALUE_TABLE_FOR_REPORT.txt', import.meta.url), 'utf8')
      .split('\n')
      .filter((l) => l.trim() && !l.startsWith('#'))
      .map((l) => l.trim().split(/\s+/).map(Number));
    expect(table.length).toBe(12);
    for (const [year, altKm, lat, lon, X, Y, Z, H, F, I, D] of table) {
      const p = model.fieldAt(lat, lon, altKm, decimalYearToEpochMs(year));
      for (const [got, want] of [
        [p.northNt, X],
        [p.eastNt, Y],
        [p.downNt, Z],
        [p.horizontalIntensityNt, H],
        [p.totalIntensityNt, F],
      ]) {
        expect(Math.abs(got - want)).toBeLessThanOrEqual(0.05 + 1e-6);
      }
      expect(Math.abs(p.inclinationDeg - I)).toBeLessThanOrEqual(0.005 + 1e-9);
      expect(Math.abs(p.declinationDeg - D)).toBeLessThanOrEqual(0.005 + 1e-9);
    }
  });

  it('MathWorks reference point: 1000 m over Natick, 2028-07-04', () => {
    const p = model.fieldAt(42.283, -71.35, 1, Date.UTC(2028, 6, 4));
    expect(p.declinationDeg).toBeCloseTo(-13.6891, 3);
    expect(p.inclinationDeg).toBeCloseTo(65.9899, 3);
    expect(p.totalIntensityNt).toBeCloseTo(50940, -1);
  });
});

describe('dates and the model window', () => {
  it("uses NOAA's decimal year: leap years have 366 days", () => {
    expect(decimalYear(Date.UTC(2024, 6, 2))).toBeCloseTo(2024 + 183 / 366, 12);
    expect(decimalYear(Date.UTC(2025, 6, 2))).toBeCloseTo(2025 + 182 / 365, 12);
    expect(decimalYear(Date.UTC(2028, 11, 31, 12))).toBeCloseTo(2028 + 365.5 / 366, 12);
    expect(decimalYear(Date.UTC(2026, 0, 1))).toBe(2026);
    for (const y of [2025.0, 2025.5, 2027.25, 2028.999]) expect(decimalYear(decimalYearToEpochMs(y))).toBeCloseTo(y, 10);
  });

  it('WMM2025 is valid from 2025-01-01 up to, not including, 2030-01-01', () => {
    const start = model.fieldAt(45, 5, 0, Date.UTC(2025, 0, 1));
    expect(start).toMatchObject({ model: 'WMM2025', validFrom: '2025-01-01', validUntil: '2030-01-01', outOfRange: false });
    // The package's own window ends on 13 Nov 2029 and throws after it; ours still answers in range.
    expect(model.fieldAt(45, 5, 0, Date.UTC(2029, 11, 31, 23, 59)).outOfRange).toBe(false);
    const after = model.fieldAt(45, 5, 0, Date.UTC(2030, 0, 1));
    expect(after.model).toBe('WMM2025');
    expect(after.outOfRange).toBe(true);
    expect(Number.isFinite(after.declinationDeg)).toBe(true);
  });

  it('late 2024 uses WMM2020, not WMM2025 run backwards', () => {
    const p = model.fieldAt(45, 5, 0, Date.UTC(2024, 11, 1));
    expect(p.model).toBe('WMM2020');
    expect(p.outOfRange).toBe(false);
    expect(model.fieldAt(45, 5, 0, Date.UTC(2024, 11, 31, 23, 59, 59)).model).toBe('WMM2020');
  });

  it('the 2016 recordings use the model valid then (WMM2015, revised 2019)', () => {
    const p = model.fieldAt(45.187778, 5.726945, 0.2, Date.parse('2016-05-31T09:14:12Z'));
    expect(p.model).toBe('WMM2015v2');
    expect(p.outOfRange).toBe(false);
    // The dataset authors quote +1.47° (WMM2015) for the lab in Grenoble.
    expect(p.declinationDeg).toBeCloseTo(1.47, 1);
  });

  it('before 2015 answers from the oldest model, flagged', () => {
    const p = model.fieldAt(45, 5, 0, Date.UTC(2010, 0, 1));
    expect(p.outOfRange).toBe(true);
    expect(Number.isFinite(p.declinationDeg)).toBe(true);
  });

  it('year boundary: the field is continuous across New Year (no step from the decimal year)', () => {
    const a = model.fieldAt(60, 25, 0, Date.UTC(2026, 11, 31, 23, 59, 59));
    const b = model.fieldAt(60, 25, 0, Date.UTC(2027, 0, 1, 0, 0, 1));
    expect(Math.abs(a.declinationDeg - b.declinationDeg)).toBeLessThan(1e-5);
  });
});

describe('places and bad input', () => {
  it('the poles answer with finite numbers', () => {
    for (const lat of [90, -90]) {
      const p = model.fieldAt(lat, 0, 0, Date.UTC(2026, 0, 1));
      expect(Number.isFinite(p.declinationDeg)).toBe(true);
      expect(Math.abs(p.inclinationDeg)).toBeGreaterThan(70); // the magnetic poles are far from the geographic ones
      expect(p.totalIntensityNt).toBeGreaterThan(50000);
    }
  });

  it('longitude 180 and -180 are the same place', () => {
    const a = model.fieldAt(-20, 180, 0, Date.UTC(2026, 0, 1));
    const b = model.fieldAt(-20, -180, 0, Date.UTC(2026, 0, 1));
    expect(a.declinationDeg).toBeCloseTo(b.declinationDeg, 9);
    expect(model.fieldAt(-20, 540, 0, Date.UTC(2026, 0, 1)).declinationDeg).toBeCloseTo(a.declinationDeg, 9);
  });

  it('latitude outside ±90, NaN, or a bad date is an error, not a number', () => {
    const when = Date.UTC(2026, 0, 1);
    expect(() => model.fieldAt(90.0001, 0, 0, when)).toThrow(DeclinationInputError);
    expect(() => model.fieldAt(-91, 0, 0, when)).toThrow(/latitude/);
    expect(() => model.fieldAt(NaN, 0, 0, when)).toThrow(/latitude/);
    expect(() => model.fieldAt(10, NaN, 0, when)).toThrow(/longitude/);
    expect(() => model.fieldAt(10, 10, Infinity, when)).toThrow(/height/);
    expect(() => model.fieldAt(10, 10, 0, NaN)).toThrow(/date/);
  });

  it('height is above the ellipsoid in km: the field weakens with height as r⁻³', () => {
    const low = model.fieldAt(0, 0, 0, Date.UTC(2026, 0, 1)).totalIntensityNt;
    const high = model.fieldAt(0, 0, 100, Date.UTC(2026, 0, 1)).totalIntensityNt;
    const ratio = high / low;
    expect(ratio).toBeGreaterThan((6378 / 6478) ** 3 * 0.97);
    expect(ratio).toBeLessThan((6378 / 6478) ** 3 * 1.03);
  });
});

describe('the COF file', () => {
  const cof = readFileSync(new URL('../../wmm/WMM2025.COF', import.meta.url), 'utf8');
  it('parses to degree 12 with epoch 2025.0', () => {
    const c = parseCof(cof);
    expect(c).toMatchObject({ name: 'WMM-2025', epoch: 2025, nMax: 12, validFromYear: 2025, validUntilYear: 2030 });
    expect(c.g[1]).toBe(-29351.8); // g(1,0)
    expect(c.dg[1]).toBe(12.0);
  });
  it('rejects a damaged file, naming the line', () => {
    expect(() => parseCof(cof.replace('-29351.8', 'abc'))).toThrow(WmmParseError);
    expect(() => parseCof(cof.replace('-29351.8', 'abc'))).toThrow(/line 2/);
    expect(() => parseCof(cof.split('\n').slice(0, 40).join('\n'))).toThrow(/9s/);
    expect(() => parseCof('')).toThrow(/line 1/);
  });
});
