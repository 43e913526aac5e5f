/**
 * `compass report [DIR] [--json]`: every trace listed in DIR/index.json (default tests/traces)
 * replayed as the tests replay it, with its accuracy figures: heading MAE against the truth after
 * the first 5 s with the gyroscope fused and without, and the calibration it was scored with.
 * The README's table is this command's output.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { toCalibration } from '../core/calibration/calibrator';
import type { MagCalibration } from '../core/calibration/model';
import { CompassEngine, type EngineSettings } from '../core/engine';
import { replayTrace } from '../core/replay';
import { type Trace, truthAt } from '../core/trace';
import { parseCliArgs } from './args';
import { nodeMagneticModel } from './node-model';
import type { StdoutWriter } from './stdout-writer';
import { BadInput, loadTraceFile } from './trace-file';

export interface IndexEntry { file: string; calibration?: string; axis?: 'screen-up' | 'camera'; peers?: string; peerSuffix?: string }

export function readIndex(dir: string): IndexEntry[] {
  const file = join(dir, 'index.json');
  let v: unknown;
  try {
    v = JSON.parse(readFileSync(file, 'utf8'));
  } catch (e) {
    throw new BadInput(`${file}: ${(e as NodeJS.ErrnoException).code ? `cannot read (${(e as NodeJS.ErrnoException).code})` : 'not valid JSON'}`);
  }
  const list = (v as { traces?: unknown }).traces;
  if (!Array.isArray(list) || !list.every((x) => typeof x === 'object' && x !== null && typeof (x as IndexEntry).file === 'string')) {
    throw new BadInput(`${file}: must be {"traces": [{"file": …}, …]}`);
  }
  return list as IndexEntry[];
}

/** The calibration `calibrate` finds on a trace, or null with the reason. */
export function fitCalibration(trace: Trace): { calibration: MagCalibration | null; message: string } {
  const e = new CompassEngine({}, nodeMagneticModel());
  replayTrace(trace, e, () => {});
  const r = e.calibrator!.solve(e.state.field ? e.state.field.totalIntensityNt / 1000 : null);
  if ('reason' in r) return { calibration: null, message: r.message };
  return { calibration: toCalibration(r), message: `${r.solver}-parameter, fit error ${r.fitErrorPercent.toFixed(2)}%` };
}

const diff = (a: number, b: number) => ((((a - b) % 360) + 540) % 360) - 180;

export function scoreTrace(trace: Trace, calibration: MagCalibration | null, axis: EngineSettings['axisMode'], noGyro: boolean): { mae: number; n: number; missing: number; coverage: number; disturbedShare: number } {
  const e = new CompassEngine({ axisMode: axis }, nodeMagneticModel());
  if (calibration) e.setCalibration(calibration);
  let sum = 0, n = 0, missing = 0, covered = 0, disturbed = 0, all = 0;
  const cursor = { i: 0 };
  replayTrace(trace, e, (s) => {
    all++;
    if (s.disturbed) disturbed++;
    if (!trace.truth || s.tMs < 5000) return;
    const truth = truthAt(trace.truth, s.tMs, cursor);
    if (truth === null) return;
    if (s.headingDeg === null) { missing++; return; }
    const err = Math.abs(diff(s.headingDeg, truth));
    sum += err;
    if (s.accuracyDeg !== null && err <= s.accuracyDeg) covered++;
    n++;
  }, { noGyro });
  return { mae: n ? sum / n : NaN, n, missing, coverage: n ? covered / n : NaN, disturbedShare: all ? disturbed / all : 0 };
}

export interface ReportRow {
  trace: string; truth: boolean; gyroscope: boolean; calibration: string;
  maeFusedDeg: number | null; maeNoGyroDeg: number | null; scored: number; missing: number;
  /** Share of scored readings whose true error lay within the stated accuracy. */
  accuracyCoverageFused: number | null; accuracyCoverageNoGyro: number | null;
  /** Share of readings flagged as disturbed (the app's own mode: fused when there is a gyroscope). */
  disturbedShare: number;
}

export function report(dir: string): ReportRow[] {
  return readIndex(dir).map((entry) => {
    const trace = loadTraceFile(join(dir, entry.file));
    let calibration: MagCalibration | null = null;
    let calText = 'background only';
    if (entry.calibration) {
      const c = fitCalibration(loadTraceFile(join(dir, entry.calibration)));
      calibration = c.calibration;
      calText = c.calibration ? `${entry.calibration.split('/').pop()!.replace(/\.trace\.json(\.gz)?$/, '')}: ${c.message}` : `refused: ${c.message}`;
    } else if (!trace.truth) {
      const c = fitCalibration(trace);
      calText = c.calibration ? `own fit: ${c.message}, |B| ${c.calibration.fieldStrengthUt.toFixed(1)} µT` : 'no fit (not diverse)';
    }
    const axis = entry.axis ?? (trace.truth?.axis === 'camera' ? 'camera' : trace.truth?.axis === 'screen-up' ? 'screen-up' : 'auto');
    const fused = trace.truth ? scoreTrace(trace, calibration, axis, false) : null;
    const plain = trace.truth ? scoreTrace(trace, calibration, axis, true) : null;
    return {
      trace: entry.file, truth: trace.truth !== null, gyroscope: trace.gyroscope !== null, calibration: calText,
      maeFusedDeg: fused && trace.gyroscope ? fused.mae : null, maeNoGyroDeg: plain ? plain.mae : null,
      scored: fused?.n ?? 0, missing: fused?.missing ?? 0,
      accuracyCoverageFused: fused && trace.gyroscope ? fused.coverage : null, accuracyCoverageNoGyro: plain ? plain.coverage : null,
      disturbedShare: (trace.gyroscope ? fused : plain)?.disturbedShare ?? 0,
    };
  });
}

export function cmdReport(args: string[], out: StdoutWriter): void {
  const { values, positionals } = parseCliArgs(args, { json: 'boolean' });
  if (positionals.length > 1) throw new BadInput('report takes at most one DIR');
  const rows = report(positionals[0] ?? 'tests/traces');
  if (values.json === true) { out.write(JSON.stringify(rows) + '\n'); return; }
  const f = (v: number | null) => (v === null || !Number.isFinite(v) ? '—' : `${v.toFixed(2)}°`);
  const p = (v: number | null) => (v === null || !Number.isFinite(v) ? '—' : `${Math.round(v * 100)}%`);
  out.write('| trace | heading MAE, gyroscope fused | heading MAE, no gyroscope | error within the stated accuracy, fused / no gyroscope | flagged disturbed | readings scored | calibration |\n|---|---|---|---|---|---|---|\n');
  for (const r of rows) {
    out.write(`| ${r.trace} | ${r.truth ? f(r.maeFusedDeg) : 'no truth'} | ${r.truth ? f(r.maeNoGyroDeg) : '—'} | ${r.truth ? `${p(r.accuracyCoverageFused)} / ${p(r.accuracyCoverageNoGyro)}` : '—'} | ${p(r.disturbedShare)} | ${r.truth ? r.scored : '—'} | ${r.calibration} |\n`);
  }
}
