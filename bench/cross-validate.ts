/**
 * `npm run cross-validate [-- GRID.json] [--rates native|browser|both]` (reads the whole set,
 * ../shared/traces/tyrex/; docs/evaluation.md): how the engine's thresholds and time constants
 * were chosen without tuning on the walks they are judged by. For each person, every candidate
 * setting is scored on the other two people's walks, the best is chosen there, and the chosen one
 * is reported on the held-out person's walks; then all three ways round, the defaults on each
 * person, and the candidate chosen on everyone. `--rates` scores the walks as recorded (the
 * default), as Chrome delivers them (src/core/browser-rates.ts), or both (each walk counts once at
 * each rate). The held-out figures end as a Markdown table (docs/results.md carries it).
 *
 * `--objective no-gyro-accuracy` chooses by the no-gyroscope ± instead (honest and tight: of the
 * headings shown, covered at least 68% of the time with a median at most twice the p68 error).
 *
 * Candidates: bench/cross-validate-grid.json, or the file given (a list of partial
 * EngineSettings, the first being {}: the defaults). Runs on two processes.
 */
import { spawn } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { nodeMagneticModel } from '../src/node/node-model';
import { type EngineSettings, type SensorRates } from '../src/core';
import { type WalkScores, TARGET_MAE_DEG, categoryOf, median, meetsTargets, scoreWalk, shownShare } from '../src/eval/walks';
import { type LoadedWalk, ROOT, SHARED_WALKS, loadWalks } from '../src/node/walk-files';

type Settings = Partial<EngineSettings>;
type RatesChoice = SensorRates | 'both';
interface Row {
  walk: string;
  user: string;
  rates: SensorRates;
  fused: number;
  noGyro: number;
  noGyroShown: number;
  plain: number;
  covFused: number;
  covNoGyro: number;
  covNoGyroShown: number;
  padFused: number;
  padNoGyro: number;
  limit: number;
  meets: boolean;
  noGyroMeets: boolean;
}

let walks: LoadedWalk[] | null = null;

function rowsFor(settings: Settings, dir: string, rates: RatesChoice): Row[] {
  const model = nodeMagneticModel();
  walks ??= loadWalks(dir);
  const each: SensorRates[] = rates === 'both' ? ['native', 'browser'] : [rates];
  return each.flatMap((r) =>
    walks!.map(({ entry, trace, calibration }) => {
      const s: WalkScores = scoreWalk(entry, trace, calibration, model, settings, r);
      const m = meetsTargets(s);
      return {
        walk: entry.walk,
        user: entry.user,
        rates: r,
        fused: s.fused.maeDeg,
        noGyro: s.noGyro.maeDeg,
        noGyroShown: shownShare(s.noGyro),
        plain: s.plain.maeDeg,
        covFused: s.fused.coverage,
        covNoGyro: s.noGyro.coverage,
        covNoGyroShown: s.noGyro.coverageShown,
        padFused: s.fused.medianStatedDeg / s.fused.errorP68Deg,
        padNoGyro: s.noGyro.medianStatedDeg / s.noGyro.errorP68Deg,
        limit: TARGET_MAE_DEG[categoryOf(entry)],
        meets: m.fused && m.noGyro,
        noGyroMeets: m.noGyro,
      };
    }),
  );
}

/**
 * How good a candidate is on some walks: first the walks meeting every MAE target, then the
 * mean of each walk's fused MAE over its limit (capped, so one hopeless walk cannot decide), then
 * the mean of the no-gyroscope MAE over the plain compass's (for candidates that differ only there).
 */
function objective(rows: Row[]): [number, number, number] {
  const met = rows.filter((r) => r.meets).length;
  const ratio = rows.reduce((a, r) => a + Math.min(3, Math.max(r.fused / r.limit, r.fused / r.plain)), 0) / rows.length;
  const noGyro = rows.reduce((a, r) => a + Math.min(3, Number.isFinite(r.noGyro) ? r.noGyro / r.plain : 3), 0) / rows.length;
  return [met, -ratio, -noGyro];
}
/** The ± without a gyroscope honest and tight (issue #23): of the headings shown, covered ≥ 68% and the median ≤ 2× the p68 error. */
const honestNoGyro = (r: Row) => r.covNoGyroShown >= 0.68 && !(r.padNoGyro > 2);

/** `--objective no-gyro-accuracy`: first the walks whose no-gyroscope ± is honest and tight, then those meeting every MAE target, then the least padding. */
function accuracyObjective(rows: Row[]): [number, number, number] {
  const pad = rows.reduce((a, r) => a + (Number.isFinite(r.padNoGyro) ? Math.min(3, r.padNoGyro) : 0), 0) / rows.length;
  return [rows.filter(honestNoGyro).length, rows.filter((r) => r.meets).length, -pad];
}
let score: (rows: Row[]) => number[] = objective;

const better = (a: number[], b: number[]) => {
  for (let k = 0; k < a.length; k++) if (a[k] !== b[k]) return a[k] > b[k];
  return false;
};

function parseArgs(argv: string[]): { grid: string; rates: RatesChoice } {
  let grid = join(ROOT, 'bench/cross-validate-grid.json');
  let rates: RatesChoice = 'native';
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--objective') {
      const v = argv[++i];
      if (v !== 'targets' && v !== 'no-gyro-accuracy') throw new Error(`--objective must be targets or no-gyro-accuracy, got "${v}"`);
      score = v === 'targets' ? objective : accuracyObjective;
    } else if (argv[i] === '--rates') {
      const v = argv[++i];
      if (v !== 'native' && v !== 'browser' && v !== 'both') throw new Error(`--rates must be native, browser or both, got "${v}"`);
      rates = v;
    } else grid = argv[i];
  }
  return { grid, rates };
}

async function main(): Promise<void> {
  const dir = SHARED_WALKS;
  if (process.argv[2] === '--child') {
    // A slice of the grid: print each candidate's rows as one JSON line.
    const [, , , gridFile, rates, from, to] = process.argv;
    const grid = JSON.parse(readFileSync(gridFile, 'utf8')) as Settings[];
    for (let i = Number(from); i < Number(to); i++) process.stdout.write(JSON.stringify({ i, rows: rowsFor(grid[i], dir, rates as RatesChoice) }) + '\n');
    return;
  }
  if (!existsSync(dir)) {
    process.stderr.write(`cross-validate: ${dir} is not here; the whole set is needed (see tests/traces/tyrex/walks.json)\n`);
    process.exit(1);
  }
  const { grid: gridFile, rates } = parseArgs(process.argv.slice(2));
  const grid = JSON.parse(readFileSync(gridFile, 'utf8')) as Settings[];
  const results: Row[][] = new Array(grid.length);
  const half = Math.ceil(grid.length / 2);
  await Promise.all(
    [
      [0, half],
      [half, grid.length],
    ]
      .filter(([a, b]) => b > a)
      .map(
        ([a, b]) =>
          new Promise<void>((resolve, reject) => {
            const child = spawn(process.execPath, ['--import', 'tsx', new URL(import.meta.url).pathname, '--child', gridFile, rates, String(a), String(b)], {
              stdio: ['ignore', 'pipe', 'inherit'],
            });
            let buf = '';
            child.stdout.on('data', (d) => {
              buf += d;
              let nl;
              while ((nl = buf.indexOf('\n')) >= 0) {
                const { i, rows } = JSON.parse(buf.slice(0, nl)) as { i: number; rows: Row[] };
                results[i] = rows;
                buf = buf.slice(nl + 1);
                process.stderr.write(`cross-validate: candidate ${i + 1}/${grid.length}: ${objective(rows)[0]} of ${rows.length} walks meet every target\n`);
              }
            });
            child.on('exit', (code) => (code === 0 ? resolve() : reject(new Error(`child exited ${code}`))));
          }),
      ),
  );
  const users = [...new Set(results[0].map((r) => r.user))].sort();
  const pick = (sel: (r: Row) => boolean) => {
    let best = 0;
    for (let i = 1; i < grid.length; i++) if (better(score(results[i].filter(sel)), score(results[best].filter(sel)))) best = i;
    return best;
  };
  const summary = (rows: Row[]) =>
    `${rows.filter((r) => r.meets).length}/${rows.length} meet every MAE target, fused MAE median ${median(rows.map((r) => r.fused)).toFixed(2)}°, fused coverage ≥68% on ${rows.filter((r) => r.covFused >= 0.68).length}; without a gyroscope ≤ plain + 1° and shown ≥ 50% on ${rows.filter((r) => r.noGyroMeets).length}, its ± covering ≥ 68% of the headings shown with a median ≤ 2× the p68 error on ${rows.filter(honestNoGyro).length}`;
  const table: string[] = [];
  for (const u of users) {
    const i = pick((r) => r.user !== u);
    const train = results[i].filter((r) => r.user !== u),
      test = results[i].filter((r) => r.user === u);
    process.stdout.write(`held out ${u}: chose candidate ${i} ${JSON.stringify(grid[i])}\n  on the others: ${summary(train)}\n  on ${u}: ${summary(test)}\n`);
    table.push(heldOutLine(u, i, grid[i], test));
  }
  for (const u of users) process.stdout.write(`the defaults (candidate 0) on ${u}: ${summary(results[0].filter((r) => r.user === u))}\n`);
  const all = pick(() => true);
  process.stdout.write(`on everyone: candidate ${all} ${JSON.stringify(grid[all])}: ${summary(results[all])}\n`);
  process.stdout.write(
    `\nHeld out (chosen on the other two people, scored on this one; ${rates === 'both' ? 'each walk at both rates' : `at ${rates} rates`}, grid ${gridFile.replace(ROOT, '')}):\n\n| held out | chosen | rates | walks meeting every target | fused MAE, median | no gyroscope ≤ plain + 1° and shown ≥ 50% | no gyroscope − plain, worst | no-gyroscope ± honest and tight |\n|---|---|---|---|---|---|---|---|\n${table.join('\n')}\n`,
  );
}

/** One held-out person's line per rate: the chosen candidate's figures on that person's walks. */
function heldOutLine(user: string, i: number, settings: Settings, rows: Row[]): string {
  const byRates = [...new Set(rows.map((r) => r.rates))];
  return byRates
    .map((rates) => {
      const g = rows.filter((r) => r.rates === rates);
      const worst = Math.max(...g.map((r) => (Number.isFinite(r.noGyro) ? r.noGyro - r.plain : Infinity)));
      return `| ${user} (${g.length} walks) | ${i === 0 ? 'the defaults' : `${i}: \`${JSON.stringify(settings)}\``} | ${rates} | ${g.filter((r) => r.meets).length}/${g.length} | ${median(g.map((r) => r.fused)).toFixed(1)}° | ${g.filter((r) => r.noGyroMeets).length}/${g.length} | ${worst >= 0 ? '+' : ''}${worst.toFixed(1)}° | ${g.filter(honestNoGyro).length}/${g.length} |`;
    })
    .join('\n');
}

main().catch((e) => {
  process.stderr.write(`cross-validate: ${(e as Error).message}\n`);
  process.exit(1);
});
