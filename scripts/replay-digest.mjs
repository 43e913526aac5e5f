#!/usr/bin/env node
/**
 * The replay's fingerprint: every trace under tests/traces (and the tyrex walks of ../shared when
 * present), replayed by the `compass` command as a user would run it (default, --no-gyro,
 * --source orientation where the trace has that stream; tyrex walks with the calibration of their
 * day and on the truth's axis), one SHA-256 of each run's stdout per line. A move that is meant to
 * change no output is checked by diffing this before and after:
 *
 *   node scripts/replay-digest.mjs > /tmp/before.txt   # … make the move …
 *   node scripts/replay-digest.mjs > /tmp/after.txt && diff /tmp/before.txt /tmp/after.txt
 */
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { copyFileSync, existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gunzipSync } from 'node:zlib';

const root = new URL('..', import.meta.url).pathname;
const tmp = mkdtempSync(join(tmpdir(), 'digest-'));
// The command bundled once (bin/compass.mjs rebuilds it when a source is newer), then run from a
// copy of its own, so that editing the sources while this runs cannot mix two versions.
execFileSync(process.execPath, [join(root, 'bin', 'compass.mjs'), 'declination', '--lat', '0', '--lon', '0', '--date', '2026-01-01'], { stdio: 'ignore' });
const frozen = join(root, 'node_modules', `.compass-digest-${process.pid}`);
mkdirSync(frozen, { recursive: true });
const bin = join(frozen, 'compass.mjs');
copyFileSync(join(root, 'node_modules', '.compass-cli', 'compass.mjs'), bin);
process.on('exit', () => rmSync(frozen, { recursive: true, force: true }));
const compass = (args) => execFileSync(process.execPath, [bin, ...args], { maxBuffer: 1 << 30, stdio: ['ignore', 'pipe', 'pipe'] });
const digest = (buf) => createHash('sha256').update(buf).digest('hex').slice(0, 16);

function hasOrientation(file) {
  const raw = readFileSync(file);
  const text = (file.endsWith('.gz') ? gunzipSync(raw) : raw).toString('utf8');
  const json = JSON.parse(text);
  return Array.isArray(json.orientation) && json.orientation.length > 0;
}

function run(label, args) {
  let out;
  try {
    out = digest(compass(args));
  } catch (e) {
    out = `exit ${e.status} ${digest(e.stdout ?? '')}`;
  }
  console.log(`${out}  ${label}`);
}

function traces(dir) {
  const out = [];
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    if (e.isDirectory()) out.push(...traces(p));
    else if (/\.trace\.json(\.gz)?$/.test(e.name)) out.push(p);
  }
  return out.sort();
}

for (const file of traces(join(root, 'tests', 'traces'))) {
  const name = file.slice(root.length);
  const orientation = hasOrientation(file);
  run(`${name}`, ['replay', file]);
  run(`${name} --no-gyro`, ['replay', file, '--no-gyro']);
  if (orientation) run(`${name} --source orientation`, ['replay', file, '--source', 'orientation']);
}

const shared = join(root, '..', 'shared', 'traces', 'tyrex');
const manifest = JSON.parse(readFileSync(join(root, 'tests', 'traces', 'tyrex', 'walks.json'), 'utf8')).walks;
if (existsSync(shared)) {
  const cals = new Map();
  for (const w of manifest) {
    const file = join(shared, `${w.walk}.trace.json.gz`);
    if (!existsSync(file)) continue;
    if (!cals.has(w.calibration)) {
      const calFile = join(tmp, `${w.calibration}.json`);
      try {
        writeFileSync(calFile, compass(['calibrate', join(shared, `${w.calibration}.trace.json.gz`)]));
        cals.set(w.calibration, calFile);
      } catch {
        cals.set(w.calibration, null);
      }
    }
    const cal = cals.get(w.calibration);
    const base = ['replay', file, '--axis', w.axis, ...(cal ? ['--calibration', cal] : [])];
    run(`shared ${w.walk}`, base);
    run(`shared ${w.walk} --no-gyro`, [...base, '--no-gyro']);
    if (hasOrientation(file)) run(`shared ${w.walk} --source orientation`, [...base, '--source', 'orientation']);
  }
  run('shared report --walks', ['report', '--walks', shared, '--json']);
} else {
  console.log('(../shared/traces/tyrex absent: only the traces in tests/)');
}
