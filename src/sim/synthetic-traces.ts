/**
 * Synthetic traces with known truth (trace format v1): a phone held in the hand at a real place,
 * turned in 90° steps (across the 0/360 seam too), with realistic sensor noise and hand tremor.
 * The field is the WMM's at the place and date, so a replay must also get the declination right.
 *
 * `npm run traces` writes them to tests/traces/synthetic/; the tests regenerate them in memory
 * and check that the committed files are exactly what this script makes.
 */
import { attitude, readings, referenceDevice, rng, trueHeadingOf, worldField, type V3 } from './scenario';
import { type FieldAtPoint } from '../core';

export interface SyntheticSpec {
  name: string;
  place: { label: string; lat: number; lon: number; altKm: number };
  recordedAt: string;
  /** Magnetometer and accelerometer rates, Hz, and the timing jitter (uniform ±, ms). */
  magHz: number;
  accHz: number;
  jitterMs: number;
  hold: 'flat' | 'upright';
  screenAngleDeg: 0 | 90 | 180 | 270;
  /** True headings of the reference direction, held in turn. */
  headingsDeg: number[];
  holdS: number;
  turnS: number;
  seed: number;
}

/** Noise as the issue states it: magnetometer 0.4 µT, accelerometer 0.04 m/s² per axis (1σ). */
export const MAG_NOISE_UT = 0.4;
export const ACC_NOISE_MS2 = 0.04;

const PLACES = {
  equator: { label: 'equator, Kampala longitude', lat: 0.0, lon: 32.58, altKm: 1.2 },
  espoo: { label: 'Espoo, Finland', lat: 60.2055, lon: 24.6559, altKm: 0.02 },
  capeTown: { label: 'Cape Town, South Africa', lat: -33.92, lon: 18.42, altKm: 0.01 },
  svalbard: { label: 'Longyearbyen, Svalbard (78°N)', lat: 78.22, lon: 15.65, altKm: 0.01 },
} as const;

const TURNS = [10, 100, 190, 280, 10, 280];

export function syntheticSpecs(): SyntheticSpec[] {
  const specs: SyntheticSpec[] = [];
  let seed = 1;
  for (const [key, place] of Object.entries(PLACES)) {
    for (const rate of ['50hz', 'chrome'] as const) {
      specs.push({
        name: `${key}-flat-${rate}`,
        place,
        recordedAt: '2026-06-01T12:00:00Z',
        magHz: rate === '50hz' ? 50 : 10,
        accHz: rate === '50hz' ? 50 : 60,
        jitterMs: rate === '50hz' ? 1 : 8,
        hold: 'flat',
        screenAngleDeg: 0,
        headingsDeg: TURNS,
        holdS: 5,
        turnS: 1,
        seed: seed++,
      });
    }
  }
  specs.push({
    name: 'espoo-upright-camera-chrome',
    place: PLACES.espoo,
    recordedAt: '2026-06-01T12:00:00Z',
    magHz: 10,
    accHz: 60,
    jitterMs: 8,
    hold: 'upright',
    screenAngleDeg: 0,
    headingsDeg: TURNS,
    holdS: 5,
    turnS: 1,
    seed: seed++,
  });
  specs.push({
    name: 'capetown-landscape-chrome',
    place: PLACES.capeTown,
    recordedAt: '2026-06-01T12:00:00Z',
    magHz: 10,
    accHz: 60,
    jitterMs: 8,
    hold: 'flat',
    screenAngleDeg: 90,
    headingsDeg: TURNS,
    holdS: 5,
    turnS: 1,
    seed: seed++,
  });
  return specs;
}

/** Smooth 0→1 over a turn (a cosine ease: no jerk at either end). */
function ease(u: number): number {
  return u <= 0 ? 0 : u >= 1 ? 1 : 0.5 - 0.5 * Math.cos(Math.PI * u);
}

/** The hold windows of a spec, ms: [turn finished, hold ends, heading]. */
export function holdWindows(spec: SyntheticSpec): Array<{ startMs: number; endMs: number; headingDeg: number }> {
  const out = [];
  const t0 = 1000;
  for (let i = 0; i < spec.headingsDeg.length; i++) {
    const start = t0 + i * (spec.holdS + spec.turnS) * 1000;
    out.push({ startMs: start, endMs: start + spec.holdS * 1000, headingDeg: spec.headingsDeg[i] });
  }
  return out;
}

export function makeSyntheticTrace(
  spec: SyntheticSpec,
  fieldAt: (lat: number, lon: number, altKm: number, ms: number) => FieldAtPoint,
): Record<string, unknown> {
  const noise = rng(spec.seed);
  const f = fieldAt(spec.place.lat, spec.place.lon, spec.place.altKm, Date.parse(spec.recordedAt));
  const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
  const holds = holdWindows(spec);
  const endMs = holds[holds.length - 1].endMs + 500;
  const axis = spec.hold === 'flat' ? 'screen-up' : 'camera';
  const ref = referenceDevice(axis, spec.screenAngleDeg);
  // Hand tremor: postural sway (slow, a few tenths of a degree) plus physiological tremor
  // (8-10 Hz, a few hundredths), as incommensurate sines with random phases.
  const phases = Array.from({ length: 9 }, () => noise.uniform() * 2 * Math.PI);
  // Held upright, a roll about the device's y axis turns the camera about the vertical: it is
  // heading sway, so it gets the heading sway's size, keeping the heading sway alike in both holds.
  const rollScale = spec.hold === 'upright' ? 0.3 : 1;
  const tremor = (tMs: number) => {
    const t = tMs / 1000;
    return {
      pitch:
        0.5 * Math.sin(2 * Math.PI * 0.31 * t + phases[0]) +
        0.15 * Math.sin(2 * Math.PI * 1.7 * t + phases[1]) +
        0.05 * Math.sin(2 * Math.PI * 8.3 * t + phases[2]),
      roll:
        rollScale *
        (0.4 * Math.sin(2 * Math.PI * 0.23 * t + phases[3]) +
          0.12 * Math.sin(2 * Math.PI * 2.1 * t + phases[4]) +
          0.05 * Math.sin(2 * Math.PI * 9.1 * t + phases[5])),
      yaw:
        0.15 * Math.sin(2 * Math.PI * 0.17 * t + phases[6]) +
        0.05 * Math.sin(2 * Math.PI * 1.3 * t + phases[7]) +
        0.03 * Math.sin(2 * Math.PI * 7.7 * t + phases[8]),
    };
  };
  // The heading of the reference direction follows the plan; yaw of the device is set so the
  // reference direction (not the top edge) points there.
  const planned = (tMs: number) => {
    for (let i = 0; i < holds.length; i++) {
      if (tMs < holds[i].endMs || i === holds.length - 1) return holds[i].headingDeg;
      const next = holds[i + 1];
      if (tMs < next.startMs) {
        const from = holds[i].headingDeg;
        let d = next.headingDeg - from;
        d = (((d % 360) + 540) % 360) - 180;
        return from + d * ease((tMs - holds[i].endMs) / (next.startMs - holds[i].endMs));
      }
    }
    return holds[0].headingDeg;
  };
  const attitudeAt = (tMs: number) => {
    const tr = tremor(tMs);
    const basePitch = spec.hold === 'flat' ? 6 : 82;
    const baseRoll = spec.hold === 'flat' ? -3 : 2;
    // At screen angle a the device is turned a degrees counter-clockwise, so its top edge
    // points a degrees to the left of the screen's top: turn the yaw to match.
    const yaw = planned(tMs) - (axis === 'screen-up' ? spec.screenAngleDeg : 0) + tr.yaw;
    return attitude(yaw, basePitch + tr.pitch, baseRoll + tr.roll);
  };
  const r2 = (v: number) => Math.round(v * 100) / 100;
  const r4 = (v: number) => Math.round(v * 10000) / 10000;
  const stream = (hz: number, make: (t: number) => V3, sigma: number, round: (v: number) => number) => {
    const rows: number[][] = [];
    const period = 1000 / hz;
    for (let k = 0; ; k++) {
      const t = 500 + k * period + (noise.uniform() * 2 - 1) * spec.jitterMs;
      if (t > endMs) break;
      const v = make(t);
      rows.push([r4(t), round(v[0] + sigma * noise.normal()), round(v[1] + sigma * noise.normal()), round(v[2] + sigma * noise.normal())]);
    }
    return rows;
  };
  const magnetometer = stream(spec.magHz, (t) => readings(attitudeAt(t), field).mag, MAG_NOISE_UT, r2);
  const accelerometer = stream(spec.accHz, (t) => readings(attitudeAt(t), field).acc, ACC_NOISE_MS2, r4);
  const truth = magnetometer.map(([t]) => [t, r4(trueHeadingOf(attitudeAt(t), ref) ?? 0) % 360]);
  return {
    format: 'compass-trace',
    version: 1,
    meta: {
      recordedAt: spec.recordedAt,
      device: 'synthetic',
      source: 'synthetic',
      notes: `scripts/synthetic-traces.ts "${spec.name}": ${spec.place.label}; ${spec.hold} hold${spec.screenAngleDeg ? `, screen at ${spec.screenAngleDeg}°` : ''}; magnetometer ${spec.magHz} Hz, accelerometer ${spec.accHz} Hz, ±${spec.jitterMs} ms jitter; noise ${MAG_NOISE_UT} µT and ${ACC_NOISE_MS2} m/s² (1σ per axis); hand tremor; ${spec.holdS} s holds at ${spec.headingsDeg.join(', ')}° true, ${spec.turnS} s turns; WMM field D ${f.declinationDeg.toFixed(2)}°, I ${f.inclinationDeg.toFixed(2)}°, F ${(f.totalIntensityUt).toFixed(2)} µT; seed ${spec.seed}`,
    },
    location: { lat: spec.place.lat, lon: spec.place.lon, altKm: spec.place.altKm },
    magnetometer,
    accelerometer,
    ...(spec.screenAngleDeg ? { screen: [[0, spec.screenAngleDeg]] } : {}),
    truth: { axis, heading: truth },
  };
}
