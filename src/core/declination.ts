/**
 * Declination and the expected field from the World Magnetic Model.
 *
 * The spherical-harmonic evaluation is the `geomagnetism` package's; this file owns the edges
 * that the package gets wrong or leaves open:
 * - NOAA's decimal year (day of year over 365 or 366; the package divides by 365 always);
 * - which model is valid when (WMM2025: 2025.0 ≤ year < 2030.0; the package's window ends on
 *   13 Nov 2029 and it throws after it, and it runs WMM2025 backwards for late 2024);
 * - out-of-range dates still answer from the nearest model, flagged;
 * - latitude outside ±90, or any non-finite input, is an error at this edge, never a number.
 */
import Model from 'geomagnetism/lib/model.js';
import type { WmmCoefficients } from './wmm-coefficients';
import { InputError } from './input-error';

export interface FieldAtPoint {
  model: string;
  /** ISO dates (UTC) of the model's validity window; `validUntil` is exclusive. */
  validFrom: string;
  validUntil: string;
  /** Degrees, east positive. */
  declinationDeg: number;
  /** Degrees, positive down. */
  inclinationDeg: number;
  totalIntensityNt: number;
  horizontalIntensityNt: number;
  /** The same in µT, the unit the sensors speak: one place converts. */
  totalIntensityUt: number;
  horizontalIntensityUt: number;
  downUt: number;
  northNt: number;
  eastNt: number;
  downNt: number;
  /** The date lies outside every model's validity window; the nearest model was extrapolated. */
  outOfRange: boolean;
}

export class DeclinationInputError extends InputError {}

/** Heights above the ellipsoid the model is asked about, km: a mine's floor to a satellite's orbit. */
export const ALT_KM_RANGE: readonly [number, number] = [-10, 1000];

const MS_PER_DAY = 86_400_000;
/** The model speaks nanotesla, the sensors microtesla. */
const NT_PER_UT = 1000;

function isLeap(year: number): boolean {
  return (year % 4 === 0 && year % 100 !== 0) || year % 400 === 0;
}

/**
 * NOAA's decimal year: year + (day of year − 1 + fraction of the day) / days in that year,
 * in UTC (so 2024-07-02T00:00Z is 2024 + 183/366, and 2025-07-02T00:00Z is 2025 + 182/365).
 */
export function decimalYear(epochMs: number): number {
  const d = new Date(epochMs);
  const year = d.getUTCFullYear();
  const start = Date.UTC(year, 0, 1);
  return year + (epochMs - start) / ((isLeap(year) ? 366 : 365) * MS_PER_DAY);
}

/** The UTC date (epoch ms) at which a decimal year begins; the inverse of `decimalYear`. */
export function decimalYearToEpochMs(decYear: number): number {
  const year = Math.floor(decYear);
  return Date.UTC(year, 0, 1) + (decYear - year) * (isLeap(year) ? 366 : 365) * MS_PER_DAY;
}

function isoDateOfYear(decYear: number): string {
  return new Date(decimalYearToEpochMs(decYear)).toISOString().slice(0, 10);
}

export interface MagneticModel {
  /** The field at a place and date. Throws DeclinationInputError on bad input (edges only). */
  fieldAt(latDeg: number, lonDeg: number, altKm: number, epochMs: number): FieldAtPoint;
  /** The model that answers for a date, and whether the date is inside its window. */
  modelFor(epochMs: number): { coefficients: WmmCoefficients; outOfRange: boolean };
}

/**
 * Builds a model from coefficient sets (any order). Each set answers inside its own window;
 * where windows overlap the newer epoch wins; outside all of them the nearest set extrapolates.
 */
export function createMagneticModel(sets: readonly WmmCoefficients[]): MagneticModel {
  if (sets.length === 0) throw new Error('createMagneticModel: at least one coefficient set is needed');
  const sorted = [...sets].sort((a, b) => b.epoch - a.epoch); // newest first
  // Time-adjusted models, cached per set and day: a phone asks again on every position fix.
  const cache = new Map<string, Model>();

  function modelFor(epochMs: number) {
    const year = decimalYear(epochMs);
    const inside = sorted.find((s) => year >= s.validFromYear && year < s.validUntilYear);
    if (inside) return { coefficients: inside, outOfRange: false };
    const newest = sorted[0];
    const oldest = sorted[sorted.length - 1];
    if (year >= newest.validUntilYear) return { coefficients: newest, outOfRange: true };
    if (year < oldest.validFromYear) return { coefficients: oldest, outOfRange: true };
    // In a gap between windows: the nearest one.
    let best = sorted[0],
      bestGap = Infinity;
    for (const s of sorted) {
      const gap = year < s.validFromYear ? s.validFromYear - year : year - s.validUntilYear;
      if (gap < bestGap) {
        bestGap = gap;
        best = s;
      }
    }
    return { coefficients: best, outOfRange: true };
  }

  function timedModel(c: WmmCoefficients, year: number): Model {
    const key = `${c.name}@${year.toFixed(6)}`;
    let m = cache.get(key);
    if (!m) {
      const dt = year - c.epoch;
      m = new Model({
        epoch: c.epoch,
        name: c.name,
        n_max: c.nMax,
        n_max_sec_var: c.nMax,
        main_field_coeff_g: c.g.map((v, i) => v + dt * c.dg[i]),
        main_field_coeff_h: c.h.map((v, i) => v + dt * c.dh[i]),
        secular_var_coeff_g: c.dg.slice(),
        secular_var_coeff_h: c.dh.slice(),
      });
      if (cache.size > 64) cache.clear();
      cache.set(key, m);
    }
    return m;
  }

  function fieldAt(latDeg: number, lonDeg: number, altKm: number, epochMs: number): FieldAtPoint {
    if (typeof latDeg !== 'number' || !Number.isFinite(latDeg) || latDeg < -90 || latDeg > 90) {
      throw new DeclinationInputError(`latitude must be a number in [-90, 90], got ${String(latDeg)}`);
    }
    if (typeof lonDeg !== 'number' || !Number.isFinite(lonDeg)) {
      throw new DeclinationInputError(`longitude must be a finite number, got ${String(lonDeg)}`);
    }
    if (typeof altKm !== 'number' || !Number.isFinite(altKm) || altKm < ALT_KM_RANGE[0] || altKm > ALT_KM_RANGE[1]) {
      throw new DeclinationInputError(`height above the ellipsoid must be a number of km in [${ALT_KM_RANGE[0]}, ${ALT_KM_RANGE[1]}], got ${String(altKm)}`);
    }
    // ±8.64e15 ms is the range of a JavaScript Date (about ±275 000 years).
    if (typeof epochMs !== 'number' || !Number.isFinite(epochMs) || Math.abs(epochMs) > 8.64e15) {
      throw new DeclinationInputError(`date must be a valid time, got ${String(epochMs)}`);
    }
    const { coefficients, outOfRange } = modelFor(epochMs);
    const year = decimalYear(epochMs);
    // Longitude in (−180, 180]: the package's Legendre code expects it so.
    const lon = ((((lonDeg + 180) % 360) + 360) % 360) - 180;
    const p = timedModel(coefficients, year).point([latDeg, lon, altKm]);
    if (![p.decl, p.incl, p.f, p.h, p.x, p.y, p.z].every(Number.isFinite)) {
      throw new DeclinationInputError(`the model has no answer at ${latDeg}, ${lonDeg}, ${altKm} km on ${new Date(epochMs).toISOString()}`);
    }
    return {
      model: coefficients.name.replace('-', ''),
      validFrom: isoDateOfYear(coefficients.validFromYear),
      validUntil: isoDateOfYear(coefficients.validUntilYear),
      declinationDeg: p.decl,
      inclinationDeg: p.incl,
      totalIntensityNt: p.f,
      horizontalIntensityNt: p.h,
      totalIntensityUt: p.f / NT_PER_UT,
      horizontalIntensityUt: p.h / NT_PER_UT,
      downUt: p.z / NT_PER_UT,
      northNt: p.x,
      eastNt: p.y,
      downNt: p.z,
      outOfRange,
    };
  }

  return { fieldAt, modelFor };
}
