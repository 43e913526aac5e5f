/**
 * Grid north: the UTM grid's north, which topographic maps are drawn on. The meridian convergence
 * (the bearing of grid north from true north) is Karney's (2011, eqs. 23–24) through the
 * `geodesy` package, in the zone the point falls in (Norway's and Svalbard's exceptions included).
 */
import { LatLon } from 'geodesy/mgrs.js';

/** UTM covers 80°S to 84°N; beyond it the polar (UPS) grids, which this app does not draw. */
export const UTM_MIN_LAT_DEG = -80;
export const UTM_MAX_LAT_DEG = 84;

export interface GridPoint {
  zone: number;
  hemisphere: 'N' | 'S';
  eastingM: number;
  northingM: number;
  convergenceDeg: number;
  mgrs: string;
}

/** The point's UTM coordinates and convergence, or null outside UTM's latitudes. */
export function utmAt(latDeg: number, lonDeg: number): GridPoint | null {
  if (!(latDeg >= UTM_MIN_LAT_DEG && latDeg <= UTM_MAX_LAT_DEG) || !Number.isFinite(lonDeg)) return null;
  const u = new LatLon(latDeg, ((lonDeg + 540) % 360) - 180).toUtm();
  return {
    zone: u.zone,
    hemisphere: u.hemisphere,
    eastingM: u.easting,
    northingM: u.northing,
    convergenceDeg: u.convergence ?? 0,
    mgrs: u.toMgrs().toString(),
  };
}

export const gridConvergenceDeg = (latDeg: number, lonDeg: number): number | null => utmAt(latDeg, lonDeg)?.convergenceDeg ?? null;
