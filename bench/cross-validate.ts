/**
 * `npm run cross-validate` (reads the whole set, ../shared/traces/tyrex/; docs/evaluation.md): how the engine's thresholds and time
 * constants were chosen without tuning on the walks they are judged by. For each person, every
 * candidate setting is scored on the other two people's walks, the best is chosen there, and the
 * chosen one is reported on the held-out person's walks; then all three ways round, the
 * defaults on each person, and the candidate chosen on everyone.
 *
 * Candidates: bench/cross-validate-grid.json, or the file given (a list of partial
 * EngineSettings, the first being {}: the defaults). Runs on two processes.
 */
import { spawn } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { nodeMagneticModel } from '../src/node/node-model';
import { type EngineSettings } from '../src/core';
import { type WalkScores, TARGET_MAE_DEG, categoryOf, median, meetsTargets, scoreWalk } from '../src/eval/walks';
import { ROOT, SHARED_WALKS, loadWalks } from '../src/node/walk-files';

type Settings = Partial<EngineSettings>;
interface Row {
  walk: string;
  user: string;
  fused: number;
  noGyro: number;
  plain: number;
  covFused: number;
  covNoGyro: number;
  padFused: number;
  padNoGyro: number;
  limit: number;
  meets: boolean;
}

function rowsFor(settings: Settings, dir: string): Row[] {
  const model = nodeMagneticModel();
  return loadWalks(dir).map(({ entry, trace, calibration }) => {
    const s: WalkScores = scoreWalk(entry, trace, calibration, model, settings);
    const m = meetsTargets(s);
    return {
      walk: entry.walk,
      user: entry.user,
      fused: s.fused.maeDeg,
      noGyro: s.noGyro.maeDeg,
      plain: s.plain.maeDeg,
      covFused: s.fused.coverage,
      covNoGyro: s.noGyro.coverage,
      padFused: s.fused.medianStatedDeg / s.fused.errorP68Deg,
      padNoGyro: s.noGyro.medianStatedDeg / s.noGyro.errorP68Deg,
      limit: TARGET_MAE_DEG[categoryOf(entry)],
      meets: m.fused && m.noGyro,
    };
  });
}

/**
 * How good a candidate is on some walks: first the walks meeting every MAE target, then the
 * mean of each walk's fused MAE over its limit (capped, so one hopeless walk cannot decide).
 */
function objective(rows: Row[]): [number, number] {
  const met = rows.filter((r) => r.meets).length;
  const ratio = rows.reduce((a, r) => a + Math.min(3, Math.max(r.fused / r.limit, r.fused / r.plain)), 0) / rows.length;
  return [met, -ratio];
}
const better = (a: [number, number], b: [number, number]) => a[0] > b[0] || (a[0] === b[0] && a[1] > b[1]);

async function main(): Promise<void> {
  const [, , mode, arg] = process.argv;
  const dir = SHARED_WALKS;
  if (mode === '--child') {
    // A slice of the grid: print each candidate's rows as one JSON line.
    const grid = JSON.parse(readFileSync(arg, 'utf8')) as Settings[];
    const [from, to] = process.argv.slice(4).map(Number);
    for (let i = from; i < to; i++) process.stdout.write(JSON.stringify({ i, rows: rowsFor(grid[i], dir) }) + '\n');
    return;
  }
  if (!existsSync(dir)) {
    process.stderr.write(`cross-validate: ${dir} is not here; the whole set is needed (see tests/traces/tyrex/walks.json)\n`);
    process.exit(1);
  }
  const gridFile = mode ?? join(ROOT, 'bench/cross-validate-grid.json');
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
            const child = spawn(process.execPath, ['--import', 'tsx', new URL(import.meta.url).pathname, '--child', gridFile, String(a), String(b)], {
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
                process.stderr.write(`cross-validate: candidate ${i + 1}/${grid.length}: ${objective(rows)[0]} walks meet every target\n`);
              }
            });
            child.on('exit', (code) => (code === 0 ? resolve() : reject(new Error(`child exited ${code}`))));
          }),
      ),
  );
  const users = [...new Set(results[0].map((r) => r.user))].sort();
  const pick = (sel: (r: Row) => boolean) => {
    let best = 0;
    for (let i = 1; i < grid.length; i++) if (better(objective(results[i].filter(sel)), objective(results[best].filter(sel)))) best = i;
    return best;
  };
  const summary = (rows: Row[]) =>
    `${rows.filter((r) => r.meets).length}/${rows.length} meet every MAE target, fused MAE median ${median(rows.map((r) => r.fused)).toFixed(2)}°, fused coverage ≥68% on ${rows.filter((r) => r.covFused >= 0.68).length}`;
  for (const u of users) {
    const i = pick((r) => r.user !== u);
    const train = results[i].filter((r) => r.user !== u),
      test = results[i].filter((r) => r.user === u);
    process.stdout.write(`held out ${u}: chose candidate ${i} ${JSON.stringify(grid[i])}\n  on the others: ${summary(train)}\n  on ${u}: ${summary(test)}\n`);
  }
  for (const u of users) process.stdout.write(`the defaults (candidate 0) on ${u}: ${summary(results[0].filter((r) => r.user === u))}\n`);
  const all = pick(() => true);
  process.stdout.write(`on everyone: candidate ${all} ${JSON.stringify(grid[all])}: ${summary(results[all])}\n`);
}

main().catch((e) => {
  process.stderr.write(`cross-validate: ${(e as Error).message}\n`);
  process.exit(1);
});
