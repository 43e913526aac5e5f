/**
 * Holds: the phone turned from one heading to the next and held there, the way a compass is
 * used, in the mixes the first synthetic suite (synthetic-traces.ts) did not try: a tumble with
 * an unknown hard and soft iron first, holds tilted up to ±30° and ±55°, a magnet that comes and
 * goes, Chrome's 10 Hz magnetometer beside a 60 Hz accelerometer, and a 60 Hz gyroscope with its
 * noise, bias and saturation, at eight places from the equator to 78°N (issue #13).
 *
 * Each scenario is a trace (format v1, built in memory: nothing here is committed) with its truth
 * and its hold windows. Readings are made from the attitude and the WMM's field at the place,
 * independently of the engine (scenario.ts).
 */
import { type FieldAtPoint } from '../core';
import { type Distortion, randomDistortion } from './tumble';
import { type M3, type V3, G, attitude, bodyRate, rng, toDevice, trueHeadingOf, worldField } from './scenario';

export interface Place {
  label: string;
  lat: number;
  lon: number;
  altKm: number;
}

/** Eight places, from the equator to 78°N, both hemispheres. */
export const HOLD_PLACES: Readonly<Record<string, Place>> = {
  equator: { label: 'the equator (Kampala longitude)', lat: 0, lon: 32.58, altKm: 1.2 },
  singapore: { label: 'Singapore', lat: 1.35, lon: 103.82, altKm: 0.02 },
  saoPaulo: { label: 'São Paulo', lat: -23.55, lon: -46.63, altKm: 0.76 },
  capeTown: { label: 'Cape Town', lat: -33.92, lon: 18.42, altKm: 0.01 },
  tokyo: { label: 'Tokyo', lat: 35.68, lon: 139.69, altKm: 0.04 },
  espoo: { label: 'Espoo', lat: 60.21, lon: 24.66, altKm: 0.02 },
  reykjavik: { label: 'Reykjavík', lat: 64.15, lon: -21.94, altKm: 0.02 },
  svalbard: { label: 'Longyearbyen (78°N)', lat: 78.22, lon: 15.65, altKm: 0.01 },
};

export type HoldKind = 'flat' | 'tilted' | 'steep' | 'tumble' | 'magnet' | 'gyro';

export interface HoldScenario {
  name: string;
  kind: HoldKind;
  place: Place;
  recordedAt: string;
  /** Rates, Hz (gyroscope 0: none), and timing jitter (uniform ±, ms). */
  magHz: number;
  accHz: number;
  gyroHz: number;
  jitterMs: number;
  /** A tumble through every orientation first, s (0: none). */
  tumbleS: number;
  /** The phone's own hard and soft iron (unknown to the engine), or none. */
  iron: Distortion | null;
  /** Each hold: the reference direction's heading (true north), and the tilt it is held at. */
  holds: Array<{ headingDeg: number; pitchDeg: number; rollDeg: number }>;
  holdS: number;
  turnS: number;
  /** A magnet on the table (world frame, µT) during this hold and the turn into it. */
  magnet: { hold: number; fieldUt: V3 } | null;
  /** The gyroscope's residual bias (rad/s), noise (1σ, rad/s) and saturation (rad/s). */
  gyro: { biasRadS: V3; noiseRadS: number; maxRadS: number };
  seed: number;
}

export const MAG_NOISE_UT = 0.4;
export const ACC_NOISE_MS2 = 0.04;

/** The 48 scenarios: six kinds at each of the eight places (the gyroscope kind is the eighth of them with one). */
export function holdScenarios(): HoldScenario[] {
  const out: HoldScenario[] = [];
  let seed = 100;
  for (const [key, place] of Object.entries(HOLD_PLACES)) {
    for (const kind of ['flat', 'tilted', 'steep', 'tumble', 'magnet', 'gyro'] as HoldKind[]) {
      const r = rng(seed);
      const maxTilt = kind === 'flat' ? 8 : kind === 'steep' ? 55 : 30;
      const holds = Array.from({ length: 8 }, () => ({
        headingDeg: 360 * r.uniform(),
        pitchDeg: (2 * r.uniform() - 1) * maxTilt,
        rollDeg: (2 * r.uniform() - 1) * maxTilt,
      }));
      const fast = kind === 'gyro';
      out.push({
        name: `${key}-${kind}`,
        kind,
        place,
        recordedAt: '2026-06-01T12:00:00Z',
        magHz: kind === 'steep' ? 50 : 10,
        accHz: kind === 'steep' ? 50 : 60,
        gyroHz: fast ? 60 : 0,
        jitterMs: kind === 'steep' ? 1 : 8,
        tumbleS: kind === 'tumble' ? 30 : 0,
        iron: kind === 'tumble' ? randomDistortion(seed, 20 + 40 * r.uniform(), 0.08, 0.04) : null,
        holds,
        holdS: fast ? 3 : 4,
        turnS: fast ? 0.5 : 1,
        magnet: kind === 'magnet' ? { hold: 2, fieldUt: [12, -16, 18] } : null,
        gyro: { biasRadS: [0.0017, -0.0012, 0.0017], noiseRadS: 0.003, maxRadS: 35 },
        seed: seed++,
      });
    }
  }
  return out;
}

export interface HoldWindow {
  startMs: number;
  endMs: number;
}

/** Where each hold begins (its turn finished) and ends, ms. */
export function holdWindowsOf(s: HoldScenario): HoldWindow[] {
  const t0 = 1000 + s.tumbleS * 1000 + s.turnS * 1000;
  return s.holds.map((_, i) => {
    const start = t0 + i * (s.holdS + s.turnS) * 1000;
    return { startMs: start, endMs: start + s.holdS * 1000 };
  });
}

const ease = (u: number) => (u <= 0 ? 0 : u >= 1 ? 1 : 0.5 - 0.5 * Math.cos(Math.PI * u));
const lerpAngle = (a: number, b: number, u: number) => a + (((((b - a) % 360) + 540) % 360) - 180) * u;

export interface HoldTrace {
  /** Trace format v1, as JSON (readTrace it). */
  json: Record<string, unknown>;
  windows: HoldWindow[];
  /** Each magnetometer reading: its time, the field it measured with the iron taken out (device frame, µT, noise kept), and the truth. */
  clean: Array<{ tMs: number; mag: V3; truthDeg: number }>;
  /** The accelerometer's rows as the trace has them: [t, x, y, z]. */
  accelerometer: number[][];
}

export function makeHoldTrace(s: HoldScenario, fieldAt: (lat: number, lon: number, altKm: number, ms: number) => FieldAtPoint): HoldTrace {
  const noise = rng(s.seed + 7);
  const f = fieldAt(s.place.lat, s.place.lon, s.place.altKm, Date.parse(s.recordedAt));
  const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
  const windows = holdWindowsOf(s);
  const endMs = windows[windows.length - 1].endMs + 300;
  const phases = Array.from({ length: 9 }, () => noise.uniform() * 2 * Math.PI);
  const tumblePhase = [noise.uniform(), noise.uniform(), noise.uniform()].map((p) => p * 2 * Math.PI);
  // Hand tremor (as in synthetic-traces.ts), and with the gyroscope a slow sway on top.
  const tremor = (t: number) => ({
    pitch:
      0.5 * Math.sin(2 * Math.PI * 0.31 * t + phases[0]) +
      0.15 * Math.sin(2 * Math.PI * 1.7 * t + phases[1]) +
      0.05 * Math.sin(2 * Math.PI * 8.3 * t + phases[2]),
    roll:
      0.4 * Math.sin(2 * Math.PI * 0.23 * t + phases[3]) +
      0.12 * Math.sin(2 * Math.PI * 2.1 * t + phases[4]) +
      0.05 * Math.sin(2 * Math.PI * 9.1 * t + phases[5]),
    yaw:
      0.15 * Math.sin(2 * Math.PI * 0.17 * t + phases[6]) +
      0.05 * Math.sin(2 * Math.PI * 1.3 * t + phases[7]) +
      0.03 * Math.sin(2 * Math.PI * 7.7 * t + phases[8]) +
      (s.gyroHz > 0 ? 1.5 * Math.sin(2 * Math.PI * 0.11 * t + phases[0]) : 0),
  });
  const tumbleAt = (t: number) => [
    360 * Math.sin((2 * Math.PI * t) / 23 + tumblePhase[0]),
    175 * Math.sin((2 * Math.PI * t) / 11 + tumblePhase[1]),
    175 * Math.sin((2 * Math.PI * t) / 7.3 + tumblePhase[2]),
  ];
  // The plan in yaw, pitch and roll: the tumble, then a turn into each hold (yaw is the top edge's heading).
  const plan = (tMs: number): [number, number, number] => {
    const t = (tMs - 1000) / 1000;
    if (s.tumbleS > 0 && t < s.tumbleS) {
      const [y, p, r] = tumbleAt(Math.max(0, t));
      return [y, p, r];
    }
    let prev: [number, number, number] =
      s.tumbleS > 0 ? (tumbleAt(s.tumbleS) as [number, number, number]) : [s.holds[0].headingDeg, s.holds[0].pitchDeg, s.holds[0].rollDeg];
    for (let i = 0; i < s.holds.length; i++) {
      const h = s.holds[i],
        w = windows[i];
      const target: [number, number, number] = [h.headingDeg, h.pitchDeg, h.rollDeg];
      if (tMs < w.startMs) {
        const u = ease((tMs - (w.startMs - s.turnS * 1000)) / (s.turnS * 1000));
        return [lerpAngle(prev[0], target[0], u), prev[1] + (target[1] - prev[1]) * u, prev[2] + (target[2] - prev[2]) * u];
      }
      if (tMs < w.endMs || i === s.holds.length - 1) return target;
      prev = target;
    }
    return prev;
  };
  const rAt = (tS: number): M3 => {
    const tMs = tS * 1000,
      [y, p, r] = plan(tMs),
      tr = tremor(tS);
    return attitude(y + tr.yaw, p + tr.pitch, r + tr.roll);
  };
  const magnetAt = (tMs: number): V3 => {
    if (!s.magnet) return [0, 0, 0];
    const w = windows[s.magnet.hold];
    return tMs >= w.startMs - s.turnS * 1000 && tMs < w.endMs ? s.magnet.fieldUt : [0, 0, 0];
  };
  const times = (hz: number) => {
    const out: number[] = [];
    for (let k = 0; ; k++) {
      const t = 500 + k * (1000 / hz) + (noise.uniform() * 2 - 1) * s.jitterMs;
      if (t > endMs) break;
      out.push(t);
    }
    return out;
  };
  const r2 = (v: number) => Math.round(v * 100) / 100;
  const r4 = (v: number) => Math.round(v * 10000) / 10000;
  const r6 = (v: number) => Math.round(v * 1e6) / 1e6;
  const iron = s.iron;
  const magnetometer: number[][] = [];
  const clean: HoldTrace['clean'] = [];
  const ref: V3 = [0, 1, 0];
  for (const t of times(s.magHz)) {
    const R = rAt(t / 1000);
    const w = magnetAt(t);
    const b = toDevice(R, [field[0] + w[0], field[1] + w[1], field[2] + w[2]]);
    const nb: V3 = [b[0] + MAG_NOISE_UT * noise.normal(), b[1] + MAG_NOISE_UT * noise.normal(), b[2] + MAG_NOISE_UT * noise.normal()];
    const raw = iron
      ? [0, 1, 2].map((i) => iron.softIron[3 * i] * nb[0] + iron.softIron[3 * i + 1] * nb[1] + iron.softIron[3 * i + 2] * nb[2] + iron.offsetUt[i])
      : nb;
    magnetometer.push([r4(t), r2(raw[0]), r2(raw[1]), r2(raw[2])]);
    clean.push({ tMs: t, mag: nb, truthDeg: trueHeadingOf(R, ref) ?? 0 });
  }
  const accelerometer = times(s.accHz).map((t) => {
    const a = toDevice(rAt(t / 1000), [0, 0, G]);
    return [r4(t), r4(a[0] + ACC_NOISE_MS2 * noise.normal()), r4(a[1] + ACC_NOISE_MS2 * noise.normal()), r4(a[2] + ACC_NOISE_MS2 * noise.normal())];
  });
  const gyroscope =
    s.gyroHz > 0
      ? times(s.gyroHz).map((t) => {
          const w = bodyRate(rAt, t / 1000, 0.002);
          const g = s.gyro;
          const clip = (v: number) => Math.max(-g.maxRadS, Math.min(g.maxRadS, v));
          return [r4(t), ...[0, 1, 2].map((i) => r6(clip(w[i] + g.biasRadS[i] + g.noiseRadS * noise.normal())))];
        })
      : undefined;
  const json: Record<string, unknown> = {
    format: 'compass-trace',
    version: 1,
    meta: {
      recordedAt: s.recordedAt,
      device: 'synthetic',
      source: 'synthetic',
      notes: `src/sim/hold-scenarios.ts "${s.name}": ${s.place.label}; ${s.kind}; magnetometer ${s.magHz} Hz, accelerometer ${s.accHz} Hz${s.gyroHz ? `, gyroscope ${s.gyroHz} Hz` : ''}, ±${s.jitterMs} ms; seed ${s.seed}`,
    },
    location: { lat: s.place.lat, lon: s.place.lon, altKm: s.place.altKm },
    magnetometer,
    accelerometer,
    ...(gyroscope ? { gyroscope } : {}),
    truth: {
      axis: 'screen-up',
      heading: clean.map((c) => {
        const h = r4(((c.truthDeg % 360) + 360) % 360);
        return [r4(c.tMs), h >= 360 ? 0 : h];
      }),
    },
  };
  return { json, windows, clean, accelerometer };
}
