/**
 * Bearing and distance between two places on the WGS84 ellipsoid: Karney's geodesic (GeographicLib,
 * the `geographiclib-geodesic` package), accurate to nanometres and converging everywhere,
 * antipodes included (where Vincenty's iteration does not).
 */
import { Geodesic } from 'geographiclib-geodesic';
import { wrap360 } from '../core';

export interface Leg {
  distanceM: number;
  /** True bearing of the geodesic where it leaves the start, degrees [0, 360). */
  initialBearingDeg: number;
  /** True bearing where it arrives (the way you face on arrival), degrees [0, 360). */
  finalBearingDeg: number;
}

export function geodesicLeg(fromLatDeg: number, fromLonDeg: number, toLatDeg: number, toLonDeg: number): Leg {
  const r = Geodesic.WGS84.Inverse(fromLatDeg, fromLonDeg, toLatDeg, toLonDeg);
  return { distanceM: r.s12 ?? NaN, initialBearingDeg: wrap360(r.azi1 ?? NaN), finalBearingDeg: wrap360(r.azi2 ?? NaN) };
}
