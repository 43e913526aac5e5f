/** Angles: wrapping and conversion. Degrees unless a name says otherwise. */

export const DEG_PER_RAD = 180 / Math.PI;
export const RAD_PER_DEG = Math.PI / 180;

/** Wraps degrees into [0, 360). Non-finite input gives 0 so callers never see NaN. */
export function wrap360(deg: number): number {
  if (!Number.isFinite(deg)) return 0;
  const r = deg % 360;
  const w = r < 0 ? r + 360 : r;
  // -1e-15 % 360 + 360 rounds to 360 exactly; keep the half-open interval.
  return w >= 360 ? 0 : w;
}

/** Wraps degrees into (−180, 180]: the signed shortest arc. */
export function wrap180(deg: number): number {
  const w = wrap360(deg);
  return w > 180 ? w - 360 : w;
}

/** Signed shortest arc from `fromDeg` to `toDeg`, in (−180, 180]. */
export function angleDiffDeg(toDeg: number, fromDeg: number): number {
  return wrap180(toDeg - fromDeg);
}

/** atan2 in degrees, wrapped to [0, 360): the compass convention (clockwise from north). */
export function atan2Deg360(y: number, x: number): number {
  return wrap360(Math.atan2(y, x) * DEG_PER_RAD);
}

/** Clamps to [−1, 1] before asin/acos so rounding never produces NaN. */
export function clampUnit(v: number): number {
  return v > 1 ? 1 : v < -1 ? -1 : v;
}

const CARDINALS_16 = ['N', 'NNE', 'NE', 'ENE', 'E', 'ESE', 'SE', 'SSE', 'S', 'SSW', 'SW', 'WSW', 'W', 'WNW', 'NW', 'NNW'] as const;
export type Cardinal16 = (typeof CARDINALS_16)[number];

/** The 16-point compass name of a heading (each sector 22.5° wide, centred on its direction). */
export function cardinal16(headingDeg: number): Cardinal16 {
  return CARDINALS_16[Math.floor(wrap360(headingDeg + 11.25) / 22.5) % 16];
}
