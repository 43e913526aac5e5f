/**
 * `compass report [DIR] [--json]` and `compass report --walks [DIR] [--json]`.
 *
 * - The traces listed in DIR/index.json (default tests/traces), replayed as the tests replay them:
 *   heading MAE against the truth after the first 5 s with the gyroscope fused and without, the
 *   stated accuracy's coverage, and the calibration each was scored with.
 * - `--walks`: every tyrex walk of tests/traces/tyrex/walks.json found in DIR (default
 *   ../shared/traces/tyrex when the workplace has it, else the subset in tests/traces/tyrex),
 *   each with its day's calibration on the truth's axis: fused, without a gyroscope, the plain
 *   compass, the phone's own compass and the best published filter (from the set's README), %
 *   flagged, ± coverage; per walk, then per phone × motion.
 * docs/results.md's tables are this command's output (`npm run results`).
 */
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { type MagCalibration, CompassEngine, type EngineSettings, replayTrace, type SensorRates, type Trace, truthAt } from '../core';
import { type WalkScores, categoryOf, median, scoreWalk } from '../eval/walks';
import { headingErrorDeg } from '../eval/score';
import { parseCliArgs } from './args';
import { fitCalibration } from '../node/fit-calibration';
import { nodeMagneticModel } from '../node/node-model';
import type { StdoutWriter } from './stdout-writer';
import { BadInput, loadTraceFile } from '../node/trace-file';
import { readIndex } from './traces-index';
import { ROOT, SHARED_WALKS, TEST_WALKS, loadWalks } from '../node/walk-files';

export function scoreTrace(
  trace: Trace,
  calibration: MagCalibration | null,
  axis: EngineSettings['axisMode'],
  noGyro: boolean,
): { mae: number; n: number; missing: number; coverage: number; disturbedShare: number } {
  const e = new CompassEngine({ axisMode: axis }, nodeMagneticModel());
  if (calibration) e.setCalibration(calibration);
  let sum = 0,
    n = 0,
    missing = 0,
    covered = 0,
    disturbed = 0,
    all = 0;
  const cursor = { i: 0 };
  replayTrace(
    trace,
    e,
    (s) => {
      all++;
      if (s.disturbed) disturbed++;
      if (!trace.truth || s.tMs < 5000) return;
      const truth = truthAt(trace.truth, s.tMs, cursor);
      if (truth === null) return;
      // A missing heading is an infinite error: counted apart, never covered.
      const err = headingErrorDeg(s.headingDeg, truth);
      if (!Number.isFinite(err)) {
        missing++;
        return;
      }
      sum += err;
      if (s.accuracyDeg !== null && err <= s.accuracyDeg) covered++;
      n++;
    },
    { noGyro },
  );
  return { mae: n ? sum / n : NaN, n, missing, coverage: n + missing ? covered / (n + missing) : NaN, disturbedShare: all ? disturbed / all : 0 };
}

export interface ReportRow {
  trace: string;
  truth: boolean;
  gyroscope: boolean;
  calibration: string;
  maeFusedDeg: number | null;
  maeNoGyroDeg: number | null;
  scored: number;
  missing: number;
  /** Share of scored readings whose true error lay within the stated accuracy (a missing heading never does). */
  accuracyCoverageFused: number | null;
  accuracyCoverageNoGyro: number | null;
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
      calText = c.calibration
        ? `${entry.calibration
            .split('/')
            .pop()!
            .replace(/\.trace\.json(\.gz)?$/, '')}: ${c.message}`
        : `refused: ${c.message}`;
    } else if (!trace.truth) {
      const c = fitCalibration(trace);
      calText = c.calibration ? `own fit: ${c.message}, |B| ${c.calibration.fieldStrengthUt.toFixed(1)} µT` : 'no fit (not diverse)';
    }
    const axis = entry.axis ?? (trace.truth?.axis === 'camera' ? 'camera' : trace.truth?.axis === 'screen-up' ? 'screen-up' : 'auto');
    const fused = trace.truth ? scoreTrace(trace, calibration, axis, false) : null;
    const plain = trace.truth ? scoreTrace(trace, calibration, axis, true) : null;
    return {
      trace: entry.file,
      truth: trace.truth !== null,
      gyroscope: trace.gyroscope !== null,
      calibration: calText,
      maeFusedDeg: fused && trace.gyroscope ? fused.mae : null,
      maeNoGyroDeg: plain ? plain.mae : null,
      scored: fused?.n ?? 0,
      missing: fused?.missing ?? 0,
      accuracyCoverageFused: fused && trace.gyroscope ? fused.coverage : null,
      accuracyCoverageNoGyro: plain ? plain.coverage : null,
      disturbedShare: (trace.gyroscope ? fused : plain)?.disturbedShare ?? 0,
    };
  });
}

/** One walk's line of the walk report. */
export interface WalkRow {
  walk: string;
  phone: string;
  user: string;
  motion: string;
  disturbed: boolean;
  category: string;
  fusedMaeDeg: number;
  noGyroMaeDeg: number;
  noGyroShownShare: number;
  plainMaeDeg: number;
  phoneOwnMaeDeg: number;
  bestPublishedMaeDeg: number;
  bestPublishedFilter: string;
  flaggedShare: number;
  coverageFused: number;
  coverageNoGyroShown: number;
  /** Median stated accuracy over the error 68% stay within (not padded: ≤ 2). */
  statedOverP68Fused: number;
  statedOverP68NoGyro: number;
  /** The default paths (NaN without an orientation stream): the platform alone, with the gyroscope, and how honest its ± is. */
  platformAloneMaeDeg: number;
  platformFusedMaeDeg: number;
  platformFlaggedShare: number;
  coveragePlatformFused: number;
  statedOverP68PlatformFused: number;
}

function walkRow(s: WalkScores): WalkRow {
  const e = s.entry;
  return {
    walk: e.walk,
    phone: e.phone,
    user: e.user,
    motion: e.motion,
    disturbed: e.disturbed,
    category: categoryOf(e),
    fusedMaeDeg: s.fused.maeDeg,
    noGyroMaeDeg: s.noGyro.maeDeg,
    noGyroShownShare: s.noGyro.n ? 1 - s.noGyro.missing / s.noGyro.n : NaN,
    plainMaeDeg: s.plain.maeDeg,
    phoneOwnMaeDeg: e.phoneOwnMaeDeg,
    bestPublishedMaeDeg: e.bestPublishedMaeDeg,
    bestPublishedFilter: e.bestPublishedFilter,
    flaggedShare: s.fused.flaggedShare,
    coverageFused: s.fused.coverage,
    coverageNoGyroShown: s.noGyro.coverageShown,
    statedOverP68Fused: s.fused.medianStatedDeg / s.fused.errorP68Deg,
    statedOverP68NoGyro: s.noGyro.medianStatedDeg / (s.noGyro.errorP68Deg > 0 && Number.isFinite(s.noGyro.errorP68Deg) ? s.noGyro.errorP68Deg : NaN),
    platformAloneMaeDeg: s.platformAlone?.maeDeg ?? NaN,
    platformFusedMaeDeg: s.platformFused?.maeDeg ?? NaN,
    platformFlaggedShare: s.platformFused?.flaggedShare ?? NaN,
    coveragePlatformFused: s.platformFused?.coverage ?? NaN,
    statedOverP68PlatformFused: s.platformFused ? s.platformFused.medianStatedDeg / s.platformFused.errorP68Deg : NaN,
  };
}

export function walkReport(dir: string, rates: SensorRates = 'native'): WalkRow[] {
  const model = nodeMagneticModel();
  const walks = loadWalks(dir);
  if (walks.length === 0) throw new BadInput(`${dir}: none of the walks of tests/traces/tyrex/walks.json is there`);
  return walks.map(({ entry, trace, calibration }) => walkRow(scoreWalk(entry, trace, calibration, model, {}, rates)));
}

/** `--rates`: which rates the walks are scored at; `both` gives the two reports, recorded rates first. */
export type RatesChoice = SensorRates | 'both';

export function parseRates(v: string | boolean | undefined, both: boolean): RatesChoice {
  const r = v ?? 'native';
  if (r === 'native' || r === 'browser' || (both && r === 'both')) return r;
  throw new BadInput(`--rates must be native${both ? ', browser or both' : ' or browser'}, got "${v}"`);
}

const RATES_HEADING: Record<SensorRates, string> = {
  native:
    '### At the recorded rates\n\nEvery stream as the phone recorded it (the magnetometer at 25–50 Hz, the accelerometer, gyroscope and orientation at 90–200 Hz, by phone).\n\n',
  browser:
    "### At the browser's rates (`--rates browser`)\n\nEach stream as Chrome delivers it to a page: the latest reading at every 100 ms for the magnetometer and every 1/60 s for the accelerometer, gyroscope and orientation, a reading not sent twice, stamped with its own time (src/core/browser-rates.ts). The plain compass is on the same readings.\n\n",
};

const deg = (v: number) => (Number.isFinite(v) ? `${v.toFixed(1)}°` : '—');
const pct = (v: number) => (Number.isFinite(v) ? `${Math.round(v * 100)}%` : '—');
const ratio = (v: number) => (Number.isFinite(v) ? v.toFixed(2) : '—');

function writeWalkTables(rows: WalkRow[], out: StdoutWriter): void {
  out.write(
    "| walk | fused | no gyroscope (headings shown) | plain compass | phone's own | best published | flagged | ± covers, fused / no gyroscope | stated ÷ p68 error, fused / no gyroscope |\n|---|---|---|---|---|---|---|---|---|\n",
  );
  for (const r of rows) {
    out.write(
      `| ${r.walk} | ${deg(r.fusedMaeDeg)} | ${deg(r.noGyroMaeDeg)} (${pct(r.noGyroShownShare)}) | ${deg(r.plainMaeDeg)} | ${deg(r.phoneOwnMaeDeg)} | ${deg(r.bestPublishedMaeDeg)} | ${pct(r.flaggedShare)} | ${pct(r.coverageFused)} / ${pct(r.coverageNoGyroShown)} | ${ratio(r.statedOverP68Fused)} / ${ratio(r.statedOverP68NoGyro)} |\n`,
    );
  }
  out.write(
    "\nThe default paths (the platform's own orientation, `--source orientation`):\n\n| walk | platform alone | platform + gyroscope | ratio | flagged | ± covers | stated ÷ p68 error |\n|---|---|---|---|---|---|---|\n",
  );
  for (const r of rows) {
    out.write(
      `| ${r.walk} | ${deg(r.platformAloneMaeDeg)} | ${deg(r.platformFusedMaeDeg)} | ${ratio(r.platformFusedMaeDeg / r.platformAloneMaeDeg)} | ${pct(r.platformFlaggedShare)} | ${pct(r.coveragePlatformFused)} | ${ratio(r.statedOverP68PlatformFused)} |\n`,
    );
  }
  out.write(
    "\nMedians per phone and per kind of walk (MAE):\n\n| group | walks | fused | no gyroscope | plain compass | phone's own | best published | platform alone | platform + gyroscope |\n|---|---|---|---|---|---|---|---|---|\n",
  );
  const groups = new Map<string, WalkRow[]>();
  for (const r of rows) {
    for (const key of [`${r.phone} · ${r.category}`, `all phones · ${r.category}`, `${r.phone} · every walk`]) {
      if (!groups.has(key)) groups.set(key, []);
      groups.get(key)!.push(r);
    }
  }
  groups.set('every walk', rows);
  for (const [key, g] of [...groups].sort(([a], [b]) => a.localeCompare(b))) {
    out.write(
      `| ${key} | ${g.length} | ${deg(median(g.map((r) => r.fusedMaeDeg)))} | ${deg(median(g.map((r) => r.noGyroMaeDeg)))} | ${deg(median(g.map((r) => r.plainMaeDeg)))} | ${deg(median(g.map((r) => r.phoneOwnMaeDeg)))} | ${deg(median(g.map((r) => r.bestPublishedMaeDeg)))} | ${deg(median(g.map((r) => r.platformAloneMaeDeg)))} | ${deg(median(g.map((r) => r.platformFusedMaeDeg)))} |\n`,
    );
  }
}

export function cmdReport(args: string[], out: StdoutWriter): void {
  const { values, positionals } = parseCliArgs(args, { json: 'boolean', walks: 'boolean', rates: 'string' });
  if (positionals.length > 1) throw new BadInput('report takes at most one DIR');
  if (values.walks === true) {
    const rates = parseRates(values.rates, true);
    const dir = positionals[0] ?? (existsSync(SHARED_WALKS) ? SHARED_WALKS : TEST_WALKS);
    if (!positionals[0] && dir === TEST_WALKS) process.stderr.write(`compass: ${SHARED_WALKS} is not here; reporting the subset in ${TEST_WALKS}\n`);
    if (rates !== 'both') {
      const rows = walkReport(dir, rates);
      if (values.json === true) out.write(JSON.stringify(rows) + '\n');
      else writeWalkTables(rows, out);
      return;
    }
    const native = walkReport(dir, 'native'),
      browser = walkReport(dir, 'browser');
    if (values.json === true) out.write(JSON.stringify({ native, browser }) + '\n');
    else {
      out.write(RATES_HEADING.native);
      writeWalkTables(native, out);
      out.write('\n' + RATES_HEADING.browser);
      writeWalkTables(browser, out);
    }
    return;
  }
  if (values.rates !== undefined) throw new BadInput('--rates goes with --walks (the traces of index.json are scored at their own rates)');
  const rows = report(positionals[0] ?? join(ROOT, 'tests/traces'));
  if (values.json === true) {
    out.write(JSON.stringify(rows) + '\n');
    return;
  }
  const f = (v: number | null) => (v === null || !Number.isFinite(v) ? '—' : `${v.toFixed(2)}°`);
  const p = (v: number | null) => (v === null || !Number.isFinite(v) ? '—' : `${Math.round(v * 100)}%`);
  out.write(
    '| trace | heading MAE, gyroscope fused | heading MAE, no gyroscope | error within the stated accuracy, fused / no gyroscope | flagged disturbed | readings scored | calibration |\n|---|---|---|---|---|---|---|\n',
  );
  for (const r of rows) {
    out.write(
      `| ${r.trace} | ${r.truth ? f(r.maeFusedDeg) : 'no truth'} | ${r.truth ? f(r.maeNoGyroDeg) : '—'} | ${r.truth ? `${p(r.accuracyCoverageFused)} / ${p(r.accuracyCoverageNoGyro)}` : '—'} | ${p(r.disturbedShare)} | ${r.truth ? r.scored : '—'} | ${r.calibration} |\n`,
    );
  }
}
