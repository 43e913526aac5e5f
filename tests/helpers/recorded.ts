/** Loading and scoring the recorded traces in tests/traces/ (shared by the tests, `compass report` and the bench). */
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { CompassEngine, type EngineSettings, type EngineState } from '../../src/core/engine';
import { replayTrace } from '../../src/core/replay';
import type { SensorRates } from '../../src/core/browser-rates';
import { type Trace, readTrace, truthAt } from '../../src/core/trace';
import { nodeMagneticModel } from '../../src/node/node-model';
import { type MagCalibration, copyCalibration } from '../../src/core/calibration/model';
import { toCalibration } from '../../src/core/calibration/calibrator';

export const ROOT = new URL('../../', import.meta.url).pathname;

export function loadTrace(path: string): Trace {
  const bytes = readFileSync(ROOT + path);
  return readTrace(JSON.parse((path.endsWith('.gz') ? gunzipSync(bytes) : bytes).toString('utf8')), path);
}

const fitted = new Map<string, MagCalibration>();

/**
 * The calibration `compass calibrate` finds on a calibration run. Fitted once per run and file
 * (several tests start from the same run); each caller gets its own copy.
 */
export function calibrationFrom(path: string): MagCalibration {
  let c = fitted.get(path);
  if (!c) {
    const e = new CompassEngine({}, nodeMagneticModel());
    replayTrace(loadTrace(path), e, () => {});
    const r = e.calibrator!.solve(e.state.field ? e.state.field.totalIntensityUt : null);
    if ('reason' in r) throw new Error(`${path}: ${r.message}`);
    c = toCalibration(r);
    fitted.set(path, c);
  }
  return copyCalibration(c);
}

export interface Row {
  tMs: number;
  headingDeg: number | null;
  magneticHeadingDeg: number | null;
  truthDeg: number | null;
  fieldUt: number;
  dipDeg: number;
  disturbed: boolean;
  accuracyDeg: number | null;
}

/** Replays a trace from a given calibration (none: background only), one row per magnetometer reading. */
export function replayRows(
  trace: Trace,
  opts: { calibration?: MagCalibration; settings?: Partial<EngineSettings>; noGyro?: boolean; rates?: SensorRates } = {},
): Row[] {
  const e = new CompassEngine({ axisMode: (trace.truth?.axis as EngineSettings['axisMode']) ?? 'auto', ...opts.settings }, nodeMagneticModel());
  if (opts.calibration) e.setCalibration(opts.calibration);
  const rows: Row[] = [];
  const cursor = { i: 0 };
  replayTrace(
    trace,
    e,
    (s: EngineState) => {
      rows.push({
        tMs: s.tMs,
        headingDeg: s.headingDeg,
        magneticHeadingDeg: s.magneticHeadingDeg,
        truthDeg: trace.truth ? truthAt(trace.truth, s.tMs, cursor) : null,
        fieldUt: s.fieldUt,
        dipDeg: s.dipDeg,
        disturbed: s.disturbed,
        accuracyDeg: s.accuracyDeg,
      });
    },
    { noGyro: opts.noGyro ?? false, rates: opts.rates ?? 'native' },
  );
  return rows;
}

export const diffDeg = (a: number, b: number) => ((((a - b) % 360) + 540) % 360) - 180;

/** Mean absolute error against the truth after `fromMs`; rows without truth are left out, rows without a heading counted. */
export function maeAfter(rows: Row[], fromMs = 5000): { mae: number; n: number; missing: number } {
  let sum = 0,
    n = 0,
    missing = 0;
  for (const r of rows) {
    if (r.tMs < fromMs || r.truthDeg === null) continue;
    if (r.headingDeg === null) {
      missing++;
      continue;
    }
    sum += Math.abs(diffDeg(r.headingDeg, r.truthDeg));
    n++;
  }
  return { mae: sum / n, n, missing };
}

/** Peer headings (tests/traces/reference/*.csv.gz): time_s and named columns. */
export function loadPeers(path: string): { tMs: Float64Array; columns: Record<string, Float64Array> } {
  const lines = gunzipSync(readFileSync(ROOT + path))
    .toString('utf8')
    .trim()
    .split('\n');
  const head = lines[0].split(',');
  const cols = head.map(() => new Float64Array(lines.length - 1));
  lines.slice(1).forEach((l, i) =>
    l.split(',').forEach((v, j) => {
      cols[j][i] = v === '' ? NaN : Number(v);
    }),
  );
  const columns: Record<string, Float64Array> = {};
  head.forEach((h, j) => {
    columns[h] = cols[j];
  });
  return { tMs: cols[0].map((s) => s * 1000), columns };
}

/**
 * How honest the stated accuracy is, after `fromMs`: the share of readings whose true error lies
 * within it, and, to show it is not padded, the median stated figure beside the error that 68% of
 * readings stay within.
 */
export function accuracyFigures(rows: Row[], fromMs = 5000): { coverage: number; medianStatedDeg: number; errorP68Deg: number; disturbedShare: number } {
  const scored = rows.filter((r) => r.tMs >= fromMs && r.truthDeg !== null && r.headingDeg !== null && r.accuracyDeg !== null);
  const err = scored.map((r) => Math.abs(diffDeg(r.headingDeg!, r.truthDeg!)));
  const within = scored.filter((r, i) => err[i] <= r.accuracyDeg!).length;
  const stated = scored.map((r) => r.accuracyDeg!).sort((a, b) => a - b);
  const sortedErr = [...err].sort((a, b) => a - b);
  return {
    coverage: within / scored.length,
    medianStatedDeg: stated[stated.length >> 1],
    errorP68Deg: sortedErr[Math.floor(0.68 * (sortedErr.length - 1))],
    disturbedShare: rows.filter((r) => r.disturbed).length / rows.length,
  };
}
