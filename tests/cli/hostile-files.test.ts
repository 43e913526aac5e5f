/**
 * The command on hostile files and options, as other tools call it (issue #20, items 2, 8, 10,
 * 11): exit 2 with one line saying what is wrong, never a stack trace; warnings do not stop a
 * replay. Few process starts: each case's logic is tested in-process in tests/core and tests/node.
 */
import { spawnSync } from 'node:child_process';
import { closeSync, existsSync, mkdtempSync, openSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';

const ROOT = new URL('../../', import.meta.url).pathname;
const SYN = 'tests/traces/synthetic/espoo-flat-chrome.trace.json';
const tmp = mkdtempSync(join(tmpdir(), 'compass-hostile-'));

function compass(...args: string[]) {
  const r = spawnSync(process.execPath, ['bin/compass.mjs', ...args], { cwd: ROOT, encoding: 'utf8', timeout: 60_000 });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

/** Runs each case; every one must exit 2 with nothing on stdout and exactly one line on stderr matching its pattern. */
function expectRefused(cases: Array<[string[], RegExp]>): void {
  for (const [args, pattern] of cases) {
    const r = compass(...args);
    const what = `compass ${args.join(' ')}`;
    expect.soft(r.code, `${what}: ${r.stderr}`).toBe(2);
    expect.soft(r.stdout, what).toBe('');
    expect.soft(r.stderr.trimEnd().split('\n'), what).toHaveLength(1);
    expect.soft(r.stderr, what).toMatch(pattern);
    expect.soft(r.stderr, what).not.toMatch(/^\s+at /m);
  }
}

describe('compass on hostile input', () => {
  it('file-system errors and bad calibrations: exit 2, one line', () => {
    const singular = join(tmp, 'singular.json');
    writeFileSync(
      singular,
      JSON.stringify({
        solver: '10',
        offset: [0, 0, 0],
        softIron: [
          [1, 1, 0],
          [1, 1, 0],
          [0, 0, 1],
        ],
        fieldStrength: 49.8,
        fitErrorPercent: 1,
      }),
    );
    const nullIndex = join(tmp, 'null-index');
    spawnSync('mkdir', [nullIndex]);
    writeFileSync(join(nullIndex, 'index.json'), 'null');
    expectRefused([
      [['plot', SYN, '--out', '/nonexistent/x.svg'], /^compass: \/nonexistent\/x\.svg: cannot write \(no such file or directory, ENOENT\)$/m],
      [['plot', SYN, '--out', tmp], /: cannot write \(is a directory, EISDIR\)$/m],
      [['report', nullIndex], /index\.json: must be \{"traces"/],
      [['replay', SYN, '--calibration', singular], /singular\.json: softIron must be positive definite/],
      [['replay', '/dev/zero'], /\/dev\/zero: is neither JSON nor gzip/],
    ]);
  });

  it.skipIf(!existsSync('/dev/full'))('stdout on a full disk: exit 2 and one line saying so', () => {
    const full = openSync('/dev/full', 'w');
    try {
      const r = spawnSync(process.execPath, ['bin/compass.mjs', 'declination', '--lat', '60', '--lon', '25', '--date', '2026-06-01'], {
        cwd: ROOT,
        encoding: 'utf8',
        stdio: ['ignore', full, 'pipe'],
        timeout: 60_000,
      });
      expect(r.status).toBe(2);
      expect(r.stderr).toBe('compass: stdout: cannot write (no space left on the device, ENOSPC)\n');
    } finally {
      closeSync(full);
    }
  });

  it("declination: ISO dates of real days, plain decimals in range, no repeated option, the model's years unless --extrapolate", () => {
    expectRefused([
      [['declination', '--lat', '60', '--lon', '25', '--date', 'June 5'], /--date must be an ISO 8601 date/],
      [['declination', '--lat', '60', '--lon', '25', '--date', '2026-02-30'], /--date must be an ISO 8601 date .*got "2026-02-30"/],
      [['declination', '--lat', '60', '--lon', '0x10'], /--lon must be a number written as a plain decimal/],
      [['declination', '--lat', '60', '--lon', '1e300'], /--lon must be a number written as a plain decimal/],
      [['declination', '--lat', '60', '--lon', '190'], /--lon must be a longitude in \[-180, 180\], got 190/],
      [['declination', '--lat', '60', '--lat', '61', '--lon', '25'], /--lat is given more than once/],
      [['replay', SYN, '--no-gyro', '--no-gyro'], /--no-gyro is given more than once/],
      [['declination', '--lat', '60', '--lon', '25', '--date', '3000-01-01'], /3000-01-01 is outside WMM2025's validity .*--extrapolate/],
    ]);
    const r = compass('declination', '--lat', '60', '--lon', '25', '--date', '3000-01-01', '--extrapolate');
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout).outOfRange).toBe(true);
  });

  it('a trace in nT with an accelerometer in g: both named on stderr, and the replay still runs', () => {
    const f = join(tmp, 'units.trace.json');
    const m: number[][] = [],
      a: number[][] = [];
    for (let i = 0; i < 50; i++) {
      m.push([i * 20, -2400, 9200, -51500]);
      a.push([i * 20, 0.04, 0.11, 0.995]);
    }
    writeFileSync(
      f,
      JSON.stringify({
        format: 'compass-trace',
        version: 1,
        meta: { recordedAt: '2026-05-01T12:00:00Z' },
        location: { lat: 60.2, lon: 24.9, altKm: 0 },
        magnetometer: m,
        accelerometer: a,
      }),
    );
    const r = compass('replay', f);
    expect(r.code).toBe(0);
    expect(r.stdout.trim().split('\n')).toHaveLength(50);
    expect(r.stderr).toMatch(/units\.trace\.json: the magnetometer reads .*likely nT, not µT/);
    expect(r.stderr).toMatch(/units\.trace\.json: the accelerometer reads .*likely g, not m\/s²/);
  });
});
