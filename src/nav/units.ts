/**
 * Bearings as people read them: the unit (degrees, the mils in use, grads) and the north they are
 * measured from (true, magnetic, or the UTM grid). Pure; a bearing here is always a true bearing
 * in degrees until it is shown.
 */
import { wrap360 } from '../core';

/**
 * Full-circle sizes. NATO's mil is 1/6400 of a turn (STANAG 2434); the Warsaw Pact's and
 * Finland's 1/6000; Sweden's streck 1/6300 (until 2007); the grad (gon) 1/400.
 */
export const ANGLE_UNITS = {
  deg: { perTurn: 360, label: '°', name: 'degrees', digits: 0 },
  'mil-nato': { perTurn: 6400, label: ' mil', name: 'mils (NATO, 6400)', digits: 0 },
  'mil-6000': { perTurn: 6000, label: ' mil', name: 'mils (6000: Finland, former Warsaw Pact)', digits: 0 },
  'mil-6300': { perTurn: 6300, label: ' str', name: 'streck (Sweden, 6300)', digits: 0 },
  grad: { perTurn: 400, label: ' gon', name: 'gon (grads, 400)', digits: 0 },
} as const;
export type AngleUnit = keyof typeof ANGLE_UNITS;
export const isAngleUnit = (x: unknown): x is AngleUnit => typeof x === 'string' && Object.hasOwn(ANGLE_UNITS, x);

export type NorthReference = 'true' | 'magnetic' | 'grid';
export const isNorthReference = (x: unknown): x is NorthReference => x === 'true' || x === 'magnetic' || x === 'grid';
export const NORTH_TAG: Record<NorthReference, string> = { true: 'T', magnetic: 'M', grid: 'G' };
export const NORTH_NAME: Record<NorthReference, string> = { true: 'true north', magnetic: 'magnetic north', grid: 'grid north' };

const wrap = (x: number, turn: number) => ((x % turn) + turn) % turn;

/** Degrees → the unit, in [0, turn). */
export function toUnit(deg: number, unit: AngleUnit): number {
  return wrap((deg * ANGLE_UNITS[unit].perTurn) / 360, ANGLE_UNITS[unit].perTurn);
}

/** The unit → degrees, in [0, 360). */
export function fromUnit(value: number, unit: AngleUnit): number {
  return wrap360((value * 360) / ANGLE_UNITS[unit].perTurn);
}

/** A bearing rounded in its unit, "0" for a full turn: 359.7° reads 0°, not 360°. */
export function formatAngle(deg: number, unit: AngleUnit): string {
  const u = ANGLE_UNITS[unit];
  const v = Math.round(toUnit(deg, unit)) % u.perTurn;
  return `${v}${u.label}`;
}

/** A bearing with its north named: "2133 mil G". */
export function formatBearing(deg: number, unit: AngleUnit, north: NorthReference): string {
  return `${formatAngle(deg, unit)} ${NORTH_TAG[north]}`;
}

/** A difference of two bearings, signed, rounded in its unit ("12°", "213 mil"). */
export function formatTurn(deg: number, unit: AngleUnit): string {
  const u = ANGLE_UNITS[unit];
  return `${Math.round((Math.abs(deg) * u.perTurn) / 360)}${u.label}`;
}

/** The back bearing: the way back along the same line. */
export const backBearingDeg = (deg: number) => wrap360(deg + 180);

/**
 * A true bearing in the chosen north: magnetic = true − declination (east positive);
 * grid = true − convergence (the bearing of grid north from true north). Null when the north
 * asked for is not known here (no declination, or no grid beyond UTM's latitudes).
 */
export function inNorth(trueDeg: number, north: NorthReference, declinationDeg: number | null, convergenceDeg: number | null): number | null {
  if (north === 'true') return wrap360(trueDeg);
  const d = north === 'magnetic' ? declinationDeg : convergenceDeg;
  return d === null ? null : wrap360(trueDeg - d);
}

/** The inverse of inNorth: a bearing read in a north, as a true bearing. */
export function fromNorth(deg: number, north: NorthReference, declinationDeg: number | null, convergenceDeg: number | null): number | null {
  if (north === 'true') return wrap360(deg);
  const d = north === 'magnetic' ? declinationDeg : convergenceDeg;
  return d === null ? null : wrap360(deg + d);
}

/** A signed angle in degrees, one decimal, with a true minus: "+5.2°", "−1.3°". */
export const formatSignedDeg = (deg: number) => `${deg >= 0 ? '+' : '−'}${Math.abs(deg).toFixed(1)}°`;

/** Distances as walkers read them: metres up to 1 km, then km with one decimal up to 100 km. */
export function formatDistance(m: number): string {
  if (m < 1000) return `${Math.round(m)} m`;
  if (m < 100_000) return `${(m / 1000).toFixed(1)} km`;
  return `${Math.round(m / 1000)} km`;
}
