/**
 * Where the sun and the moon are: azimuth (true, from north, clockwise) and altitude (above the
 * horizon, with standard refraction) for a time and a place, by `astronomy-engine` (VSOP87 and a
 * truncated ELP; under an arcminute). Loaded only when a screen needs it.
 */
import { Body, Equator, Horizon, Illumination, Observer } from 'astronomy-engine';

export interface SkyPosition {
  azimuthDeg: number;
  altitudeDeg: number;
}
export interface Sky {
  sun: SkyPosition;
  moon: SkyPosition & { illuminatedFraction: number };
}

function position(body: Body, when: Date, obs: Observer): SkyPosition {
  const eq = Equator(body, when, obs, true, true);
  const h = Horizon(when, obs, eq.ra, eq.dec, 'normal');
  return { azimuthDeg: h.azimuth, altitudeDeg: h.altitude };
}

export function skyAt(epochMs: number, latDeg: number, lonDeg: number, heightM = 0): Sky {
  const when = new Date(epochMs),
    obs = new Observer(latDeg, lonDeg, heightM);
  return { sun: position(Body.Sun, when, obs), moon: { ...position(Body.Moon, when, obs), illuminatedFraction: Illumination(Body.Moon, when).phase_fraction } };
}
