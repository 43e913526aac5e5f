/**
 * Scoring the hold scenarios (src/sim/hold-scenarios.ts) against the physical floor (oracle.ts): for every
 * hold, from 1.5 s after its turn to its end, the engine's RMS and worst error and the oracle's.
 * Pure: shared by the tests and the bench.
 */
import { type MagneticModel, CompassEngine, type EngineSettings, replayTrace, readTrace } from '../core';
import type { HoldScenario, HoldTrace } from '../sim/hold-scenarios';
import { oracleHeadings } from './oracle';
import { headingErrorDeg } from './score';

/** How long after a turn a hold counts as settled, ms. */
export const SETTLE_MS = 1500;

export interface HoldScore {
  hold: number;
  n: number;
  rmsDeg: number;
  maxDeg: number;
  oracleRmsDeg: number;
  oracleMaxDeg: number;
  missing: number;
}

export interface ScenarioScore {
  name: string;
  holds: HoldScore[];
  /** Over every settled reading of every hold. */
  rmsDeg: number;
  maxDeg: number;
  oracleRmsDeg: number;
  oracleMaxDeg: number;
  missing: number;
}

export function scoreHolds(s: HoldScenario, h: HoldTrace, model: MagneticModel, settings: Partial<EngineSettings> = {}): ScenarioScore {
  const trace = readTrace(h.json, s.name);
  const decl = model.fieldAt(s.place.lat, s.place.lon, s.place.altKm, trace.recordedAtMs).declinationDeg;
  const oracle = oracleHeadings({ mag: h.clean, accelerometer: h.accelerometer, windows: h.windows, declinationDeg: decl });
  const engine = new CompassEngine({ axisMode: 'screen-up', ...settings }, model);
  const shown: Array<number | null> = [];
  replayTrace(trace, engine, (st) => {
    shown.push(st.headingDeg);
  });
  const holds: HoldScore[] = [];
  let n = 0,
    sum2 = 0,
    max = 0,
    osum2 = 0,
    omax = 0,
    missing = 0;
  h.windows.forEach((w, k) => {
    // With a magnet there the field is not the Earth's: that hold is the engine's to flag, not to
    // settle. The first hold is the start (no turn before it), except after a tumble.
    if (s.magnet && s.magnet.hold === k) return;
    if (k === 0 && s.tumbleS === 0) return;
    let hn = 0,
      hs = 0,
      hm = 0,
      os = 0,
      om = 0,
      hmiss = 0;
    for (let i = 0; i < h.clean.length; i++) {
      const c = h.clean[i];
      if (c.tMs < w.startMs + SETTLE_MS || c.tMs >= w.endMs) continue;
      const e = headingErrorDeg(shown[i], c.truthDeg);
      const o = headingErrorDeg(oracle[i], c.truthDeg);
      if (!Number.isFinite(e)) {
        hmiss++;
        continue;
      }
      hn++;
      hs += e * e;
      hm = Math.max(hm, e);
      os += o * o;
      om = Math.max(om, o);
    }
    holds.push({ hold: k, n: hn, rmsDeg: Math.sqrt(hs / hn), maxDeg: hm, oracleRmsDeg: Math.sqrt(os / hn), oracleMaxDeg: om, missing: hmiss });
    n += hn;
    sum2 += hs;
    max = Math.max(max, hm);
    osum2 += os;
    omax = Math.max(omax, om);
    missing += hmiss;
  });
  return { name: s.name, holds, rmsDeg: Math.sqrt(sum2 / n), maxDeg: max, oracleRmsDeg: Math.sqrt(osum2 / n), oracleMaxDeg: omax, missing };
}

/**
 * Issue #13's bounds for one hold: RMS within 0.5° or 1.2× the oracle's (where noise alone is
 * more), worst within 2° or 1.25× the oracle's; after a tumble with unknown iron 1° and 2°; with
 * a gyroscope 0.5° RMS everywhere.
 */
export function holdBounds(s: HoldScenario, h: HoldScore): { rmsDeg: number; maxDeg: number } {
  if (s.kind === 'gyro') return { rmsDeg: 0.5, maxDeg: Math.max(2, 1.25 * h.oracleMaxDeg) };
  if (s.kind === 'tumble') return { rmsDeg: Math.max(1, 1.2 * h.oracleRmsDeg), maxDeg: Math.max(2, 1.25 * h.oracleMaxDeg) };
  return { rmsDeg: Math.max(0.5, 1.2 * h.oracleRmsDeg), maxDeg: Math.max(2, 1.25 * h.oracleMaxDeg) };
}
