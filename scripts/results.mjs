#!/usr/bin/env node
/**
 * `npm run results [-- walks|traces|bench ...]`: regenerates docs/results.md from the commands
 * that measure the project, so the figures there are never typed by hand:
 *
 * - `traces`: `compass report`, every trace of tests/traces/index.json against its truth;
 * - `walks`:  `compass report --walks --rates both`, the tyrex walks at the recorded rates and at
 *             the browser's (the whole set of ../shared/traces/tyrex when that folder is beside
 *             the repository, else the subset in tests/traces/tyrex, and the page says which);
 * - `heldout`: `npm run cross-validate -- GRID --rates both` for the two grids of issue #23 (the
 *             no-gyroscope filter's motion rule, and its ±), the per-person held-out figures at
 *             both rates (needs the whole set; about half an hour on two busy cores);
 * - `bench`:  `npm run bench` (slow: it builds the app and drives Chromium when there is one).
 *
 * With no argument all three are run. Each section is stamped with the commit and the date it
 * was measured on; a section not asked for is kept as it was, with its own older stamp, so a
 * quick `npm run results -- walks` does not pass old bench figures off as new.
 */
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const OUT = join(ROOT, 'docs', 'results.md');
const SHARED_WALKS = resolve(ROOT, '..', 'shared', 'traces', 'tyrex');
const SECTIONS = ['traces', 'walks', 'heldout', 'bench'];

const asked = process.argv.slice(2);
for (const a of asked) {
  if (!SECTIONS.includes(a)) {
    process.stderr.write(`results: unknown section "${a}" (choose from ${SECTIONS.join(', ')})\n`);
    process.exit(2);
  }
}
const wanted = asked.length ? asked : SECTIONS;

function git(...args) {
  return execFileSync('git', args, { cwd: ROOT, encoding: 'utf8' }).trim();
}

/** The commit the figures belong to; uncommitted changes to the measured code are said, not hidden. */
function stamp() {
  const commit = git('rev-parse', '--short', 'HEAD');
  const dirty = git('status', '--porcelain', '--', 'src', 'bench', 'bin', 'tests', 'wmm', 'package.json', 'vite.config.ts') !== '';
  const cpu = cpus();
  // The load says whether timings were taken on a busy machine: the bench's figures scale with it.
  return `Measured on commit \`${commit}\`${dirty ? ' with uncommitted changes' : ''}, ${new Date().toISOString().slice(0, 16).replace('T', ' ')} UTC, Node ${process.version}, ${cpu.length} × ${cpu[0]?.model.trim() ?? 'unknown CPU'}, load average ${loadavg()[0].toFixed(1)} when it started.`;
}

/** Runs a command, its stdout as the figures; its stderr goes to ours so progress is seen. */
function run(cmd, args) {
  process.stderr.write(`results: ${cmd} ${args.join(' ')}\n`);
  const r = spawnSync(cmd, args, { cwd: ROOT, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'], maxBuffer: 64 * 1024 * 1024 });
  if (r.status !== 0) {
    process.stderr.write(`results: ${cmd} ${args.join(' ')} failed (exit ${r.status ?? r.signal}); docs/results.md left as it was\n`);
    process.exit(1);
  }
  return r.stdout.trim();
}

const compass = (...args) => run(process.execPath, [join(ROOT, 'bin', 'compass.mjs'), ...args]);

const make = {
  traces: () =>
    [
      '## Recorded and synthetic traces (`compass report`)',
      '',
      stamp(),
      '',
      'Every trace of `tests/traces/index.json`, replayed as the tests replay it: heading MAE against the truth after the first 5 s, with the gyroscope fused and without, the share of readings whose error lay within the stated accuracy (a missing heading never does), the share flagged disturbed, and the calibration each was scored with. What the figures mean: [testing.md](testing.md#recorded-traces).',
      '',
      compass('report'),
    ].join('\n'),
  walks: () => {
    const whole = existsSync(SHARED_WALKS);
    return [
      '## The tyrex walks (`compass report --walks`)',
      '',
      stamp(),
      whole
        ? 'Read from the whole set (`../shared/traces/tyrex/`, beside the repository): all the walks of `tests/traces/tyrex/walks.json`.'
        : '**`../shared/traces/tyrex/` is not beside the repository here, so these are only the walks copied into `tests/traces/tyrex/` (the subset), not the whole set.**',
      '',
      "Each walk with its day's calibration, on the truth's axis, scored from the first truth + 5 s. What the columns mean and how they compare with the targets: [evaluation.md](evaluation.md).",
      '',
      compass('report', '--walks', ...(whole ? [SHARED_WALKS] : [join(ROOT, 'tests', 'traces', 'tyrex')]), '--rates', 'both'),
    ].join('\n');
  },
  heldout: () => {
    if (!existsSync(SHARED_WALKS))
      return '## Held out by person (`npm run cross-validate`)\n\n**`../shared/traces/tyrex/` is not beside the repository here, so the cross-validation (which needs the whole set) was not run.**';
    const fold = (title, grid, extra) => {
      const out = run(process.execPath, ['--import', 'tsx', join(ROOT, 'bench', 'cross-validate.ts'), join(ROOT, 'bench', grid), '--rates', 'both', ...extra]);
      const cut = out.indexOf('Held out (');
      return [`### ${title}`, '', out.slice(cut), '', 'Each fold as the command printed it:', '', '```', out.slice(0, cut).trim(), '```'].join('\n');
    };
    const moving = fold("The no-gyroscope heading filter's motion rule", 'cross-validate-moving-grid.json', []);
    const accuracy = fold('The no-gyroscope ±', 'cross-validate-accuracy-no-gyro-grid.json', ['--objective', 'no-gyro-accuracy']);
    return [
      '## Held out by person (`npm run cross-validate`)',
      '',
      stamp(),
      '',
      "The settings issue #23 added, each chosen on two people's walks at both rates and scored on the third person's, at each rate: when the tilt compass's scatter is motion, not noise, and how short its mean is then (`bench/cross-validate-moving-grid.json`, chosen by the walks meeting every MAE target); and how much of the field's mismatch the no-gyroscope ± counts (`bench/cross-validate-accuracy-no-gyro-grid.json`, chosen by the walks whose no-gyroscope ± covers at least 68% of the headings shown with a median at most twice the p68 error). What the objectives are: [evaluation.md](evaluation.md#no-in-sample-tuning).",
      '',
      moving,
      '',
      accuracy,
    ].join('\n');
  },
  bench: () =>
    [
      '## Benchmarks (`npm run bench`)',
      '',
      stamp(),
      '',
      'Figures, never pass/fail; the best of a few repeats, on a machine that may be shared, so timings vary between runs (the budgets they are held against: [architecture.md](architecture.md#budgets)).',
      '',
      run('npm', ['run', '--silent', 'bench']),
    ].join('\n'),
};

/** The sections of the current file, by name, so those not regenerated are kept with their stamps. */
function currentSections() {
  const kept = {};
  if (!existsSync(OUT)) return kept;
  const text = readFileSync(OUT, 'utf8');
  for (const name of SECTIONS) {
    const m = text.match(new RegExp(`<!-- results:${name} -->\\n([\\s\\S]*?)\\n<!-- /results:${name} -->`));
    if (m) kept[name] = m[1];
  }
  return kept;
}

const sections = currentSections();
for (const name of wanted) sections[name] = make[name]();

const body = SECTIONS.map(
  (name) => `<!-- results:${name} -->\n${sections[name] ?? `## ${name}\n\nNot measured yet: \`npm run results -- ${name}\`.`}\n<!-- /results:${name} -->`,
).join('\n\n');
writeFileSync(
  OUT,
  `# Results

Generated by \`npm run results\` (scripts/results.mjs) from the commands named in each section; do
not edit by hand. \`npm run results -- walks\` (or \`traces\`, \`bench\`) regenerates one section and
keeps the others with their own stamps. The tables the README carried before, with the commits
they were measured on: [results-earlier.md](results-earlier.md).

${body}
`,
);
process.stderr.write(`results: wrote ${OUT} (${wanted.join(', ')})\n`);
