/**
 * The sun as an independent check of the compass: the user aims the phone at the sun and taps; the
 * difference between the sun's azimuth (from the time and place) and the compass's heading of the
 * aimed axis is how far the compass is off. Pure.
 *
 * The sighting's own uncertainty (1σ, as the compass's ± is stated): aiming by the top edge of a
 * flat phone, about 2° (judging a direction by eye along an edge, plus the sun's 0.27° radius);
 * through the camera's crosshair, about 0.7° (the crosshair, and the camera's axis against the
 * phone's). A sideways aiming error e is an azimuth error e / cos(altitude), so a high sun is
 * refused: by the edge above 60°, by the camera above 75°. The compass's side is its headings over
 * the second before the tap: their mean is the reading, their scatter its noise.
 */
import { wrap180 } from '../core';
import type { SkyPosition } from './sky';

export type SightingAxis = 'top-edge' | 'camera';

export const SIGHTING_SD_DEG: Record<SightingAxis, number> = { 'top-edge': 2, camera: 0.7 };
export const MAX_SUN_ALTITUDE_DEG: Record<SightingAxis, number> = { 'top-edge': 60, camera: 75 };
/** Below this the sun is too low to trust (refraction, hills): refuse. */
export const MIN_SUN_ALTITUDE_DEG = 2;

export interface Sighting {
  sun: SkyPosition;
  axis: SightingAxis;
  /**
   * The compass's true headings of the aimed axis over the sighting (the second up to the tap),
   * degrees; a null is a moment with no heading, and refuses the sighting.
   */
  headingsDeg: ReadonlyArray<number | null>;
}

/** At least this many headings make a sighting (about half a second of a 10 Hz compass). */
export const MIN_SIGHTING_HEADINGS = 5;

export type SunCheck = { ok: true; offsetDeg: number; uncertaintyDeg: number; sightingSdDeg: number } | { ok: false; message: string };

/**
 * How far the compass is off: the correction to add to its heading (positive: the compass reads
 * too far west, i.e. too low), with the uncertainty of the sighting and the compass together.
 */
export function checkAgainstSun(s: Sighting): SunCheck {
  const hs = s.headingsDeg;
  if (hs.length === 0 || hs.some((h) => h === null || !Number.isFinite(h)))
    return { ok: false, message: 'The compass shows no heading now: there is nothing to check.' };
  if (hs.length < MIN_SIGHTING_HEADINGS) return { ok: false, message: 'Hold the phone on the sun a moment longer, then tap.' };
  if (!(s.sun.altitudeDeg >= MIN_SUN_ALTITUDE_DEG))
    return { ok: false, message: s.sun.altitudeDeg < 0 ? 'The sun is below the horizon here now.' : 'The sun is too low to aim at reliably.' };
  if (s.sun.altitudeDeg > MAX_SUN_ALTITUDE_DEG[s.axis]) {
    return {
      ok: false,
      message:
        s.axis === 'top-edge'
          ? `The sun is ${Math.round(s.sun.altitudeDeg)}° high: too high to aim at with the top edge. Hold the phone upright and use the camera.`
          : `The sun is ${Math.round(s.sun.altitudeDeg)}° high: too high to tell its direction well. Try in the morning or the evening.`,
    };
  }
  // The circular mean of the headings, and their scatter about it: the compass's own noise during
  // the sighting. (Its stated ± is not added: that covers the very error being measured.)
  let sx = 0,
    sy = 0;
  for (const h of hs as number[]) {
    sx += Math.sin((h * Math.PI) / 180);
    sy += Math.cos((h * Math.PI) / 180);
  }
  const meanDeg = (Math.atan2(sx, sy) * 180) / Math.PI;
  let v = 0;
  for (const h of hs as number[]) v += wrap180(h - meanDeg) ** 2;
  const scatterDeg = Math.sqrt(v / (hs.length - 1));
  if (scatterDeg > 5)
    return { ok: false, message: `The heading moved ${Math.round(scatterDeg)}° during the sighting: hold the phone still on the sun, then tap.` };
  const sightingSdDeg = SIGHTING_SD_DEG[s.axis] / Math.cos((s.sun.altitudeDeg * Math.PI) / 180);
  return { ok: true, offsetDeg: wrap180(s.sun.azimuthDeg - meanDeg), uncertaintyDeg: Math.hypot(sightingSdDeg, scatterDeg), sightingSdDeg };
}
