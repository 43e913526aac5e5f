/** Scoring a replay against a trace's truth. */
import { CompassEngine, type EngineSettings } from '../../src/core/engine';
import { replayTrace } from '../../src/core/replay';
import { type Trace, truthAt } from '../../src/core/trace';
import { nodeMagneticModel } from '../../src/node/node-model';
import { headingError } from '../../src/sim/scenario';

export interface ReplayRow {
  tMs: number;
  headingDeg: number | null;
  truthDeg: number | null;
  axis: string;
}

export function replayRows(trace: Trace, settings: Partial<EngineSettings> = {}): ReplayRow[] {
  const engine = new CompassEngine(settings, nodeMagneticModel());
  const rows: ReplayRow[] = [];
  const cursor = { i: 0 };
  replayTrace(trace, engine, (s) => {
    rows.push({ tMs: s.tMs, headingDeg: s.headingDeg, truthDeg: trace.truth ? truthAt(trace.truth, s.tMs, cursor) : null, axis: s.axis });
  });
  return rows;
}

export interface WindowScore {
  n: number;
  rmsDeg: number;
  maxDeg: number;
  missing: number;
}

/** Errors of rows with tMs in [fromMs, toMs). A row without a heading counts as missing. */
export function scoreWindow(rows: ReplayRow[], fromMs: number, toMs: number): WindowScore {
  let n = 0,
    sum2 = 0,
    max = 0,
    missing = 0;
  for (const r of rows) {
    if (r.tMs < fromMs || r.tMs >= toMs || r.truthDeg === null) continue;
    if (r.headingDeg === null) {
      missing++;
      continue;
    }
    const e = headingError(r.headingDeg, r.truthDeg);
    n++;
    sum2 += e * e;
    if (e > max) max = e;
  }
  return { n, rmsDeg: n ? Math.sqrt(sum2 / n) : NaN, maxDeg: max, missing };
}
