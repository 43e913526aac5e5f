/**
 * The `compass` command as other tools call it (../shared/cli-contract.md): the keys of its JSON
 * on stdout, human messages on stderr, exit 0 / 2, one line naming the file and what is wrong,
 * and what each option changes. Every run is started once, all at once, before the tests look at
 * them. How good the headings and fits are is checked in-process (tests/traces/: recorded.test.ts
 * for the calibration runs, the walks and the report's scoring; walks.test.ts for the platform's
 * orientation path; synthetic.test.ts for the reference direction; tests/core/course.test.ts for
 * the GNSS course).
 */
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { isAbsolute, join } from 'node:path';
import { gunzipSync, gzipSync } from 'node:zlib';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';

const ROOT = new URL('../../', import.meta.url).pathname;
const tmp = mkdtempSync(join(tmpdir(), 'compass-cli-'));
const SYN = 'tests/traces/synthetic/espoo-flat-chrome.trace.json';
const UPRIGHT = 'tests/traces/synthetic/espoo-upright-camera-chrome.trace.json';
const CAL_RUN = 'tests/traces/tyrex/nexus5_magcal_d1.trace.json.gz';
const REPLAY_KEYS = ['t', 'heading', 'magneticHeading', 'declination', 'axis', 'calibration', 'accuracyDeg', 'disturbed', 'source'];
const CALIBRATION_KEYS = ['solver', 'offset', 'softIron', 'fieldStrength', 'fitErrorPercent', 'samplesUsed', 'coverage'];

interface Run {
  code: number | null;
  stdout: string;
  stderr: string;
}
type Line = {
  t: number;
  heading: number | null;
  magneticHeading: number | null;
  declination: number | null;
  axis: string;
  calibration: string;
  source: string;
} & Record<string, unknown>;

/** The command's output: one JSON object a line. */
const jsonLines = (stdout: string): Line[] =>
  stdout
    .trim()
    .split('\n')
    .map((l) => JSON.parse(l));
const readJson = (path: string) => {
  const bytes = readFileSync(isAbsolute(path) ? path : join(ROOT, path));
  return JSON.parse((path.endsWith('.gz') ? gunzipSync(bytes) : bytes).toString('utf8'));
};
const write = (name: string, text: string | Buffer) => {
  const f = join(tmp, name);
  writeFileSync(f, text);
  return f;
};

/** The command as other tools call it: the package's `bin` (bin/compass.mjs), in a fresh process. */
function compass(args: readonly string[]): Promise<Run> {
  return new Promise((resolve, reject) => {
    const p = spawn(process.execPath, ['bin/compass.mjs', ...args], { cwd: ROOT });
    const out: Buffer[] = [],
      err: Buffer[] = [];
    p.stdout.on('data', (b: Buffer) => out.push(b));
    p.stderr.on('data', (b: Buffer) => err.push(b));
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, stdout: Buffer.concat(out).toString('utf8'), stderr: Buffer.concat(err).toString('utf8') }));
  });
}

/** Runs every command line of `runs`, a few at a time (two cores: more only queue). */
async function runAll<K extends string>(runs: Record<K, readonly string[]>, atOnce = 3): Promise<Record<K, Run>> {
  const names = Object.keys(runs) as K[];
  const done = {} as Record<K, Run>;
  let next = 0;
  const worker = async () => {
    while (next < names.length) {
      const k = names[next++];
      done[k] = await compass(runs[k]);
    }
  };
  await Promise.all(Array.from({ length: atOnce }, worker));
  return done;
}

/** The first 20 s of every stream of a trace, and of its truth: the options' effect, cheaply. */
function firstSeconds(path: string, name: string): string {
  const j = readJson(path);
  for (const k of Object.keys(j)) if (Array.isArray(j[k])) j[k] = j[k].filter((row: number[]) => row[0] < 20_000);
  if (j.truth) j.truth.heading = j.truth.heading.filter((row: number[]) => row[0] < 20_000);
  return write(name, JSON.stringify(j));
}

/** The synthetic flat trace with GNSS fixes at driving speed (20 m/s on a course of 135°). */
function driving(): string {
  const j = readJson(SYN);
  const t0 = j.magnetometer[0][0],
    t1 = j.magnetometer[j.magnetometer.length - 1][0];
  j.geolocation = [];
  for (let t = t0; t <= t1; t += 1000) j.geolocation.push([t, j.location.lat, j.location.lon, 5, 20, 135]);
  return write('drive.trace.json', JSON.stringify(j));
}

let r: Record<string, Run>;
let calibrationText: string;
let reportDir = '';

afterAll(() => {
  rmSync(tmp, { recursive: true, force: true });
  if (reportDir) rmSync(reportDir, { recursive: true, force: true });
});

beforeAll(async () => {
  // First alone: it brings the command's bundle up to date (once, not in every process), and its
  // output is the calibration the replays below start from.
  const calibrated = await compass(['calibrate', CAL_RUN]);
  calibrationText = calibrated.stdout;
  const cal = write('cal.json', calibrationText);
  const walk = firstSeconds('tests/traces/tyrex/Jakob_iPhone4S_Dist_AR.trace.json.gz', 'walk.trace.json');
  const noLocation = (() => {
    const j = readJson(SYN);
    delete j.location;
    return write('noloc.trace.json', JSON.stringify(j));
  })();
  const badRow = (() => {
    const j = readJson(SYN);
    j.accelerometer[7] = [1, 2];
    return write('row.trace.json', JSON.stringify(j));
  })();
  const handful = (() => {
    const j = readJson(CAL_RUN);
    j.magnetometer = j.magnetometer.slice(0, 20);
    return write('handful.trace.json', JSON.stringify(j));
  })();
  const drive = driving();
  const report = (reportDir = mkdtempSync(join(tmpdir(), 'compass-report-')));
  writeFileSync(join(report, 'index.json'), JSON.stringify({ traces: [{ file: 'flat.trace.json' }, { file: 'upright.trace.json', axis: 'camera' }] }));
  writeFileSync(join(report, 'flat.trace.json'), readFileSync(join(ROOT, SYN)));
  writeFileSync(join(report, 'upright.trace.json'), readFileSync(join(ROOT, UPRIGHT)));
  r = {
    calibrate: calibrated,
    ...(await runAll({
      declination: ['declination', '--lat', '42.283', '--lon', '-71.35', '--alt-km', '1', '--date', '2028-07-04'],
      declinationOutOfRange: ['declination', '--lat', '45', '--lon', '5', '--date', '2030-01-01', '--extrapolate'],
      points: [
        'declination',
        '--points',
        write(
          'points.json',
          JSON.stringify([
            { lat: 60, lon: 25, altKm: 0, date: '2026-01-01' },
            { lat: -34, lon: 18, date: '2027-06-01' },
            { lat: 45, lon: 5, date: '2030-01-01' },
          ]),
        ),
        '--extrapolate',
      ],
      latOutside: ['declination', '--lat', '95', '--lon', '0'],
      latNotNumber: ['declination', '--lat', 'abc', '--lon', '0'],
      lonMissing: ['declination', '--lat', '10'],
      dateBad: ['declination', '--lat', '10', '--lon', '0', '--date', 'yesterday'],
      pointsBad: [
        'declination',
        '--points',
        write(
          'bad-points.json',
          JSON.stringify([
            { lat: 10, lon: 10 },
            { lat: 'x', lon: 0 },
          ]),
        ),
      ],
      flat: ['replay', SYN],
      gzipped: ['replay', write('a.trace.json.gz', gzipSync(readFileSync(join(ROOT, SYN))))],
      upright: ['replay', UPRIGHT],
      uprightForced: ['replay', UPRIGHT, '--axis', 'screen-up'],
      noLocation: ['replay', noLocation],
      vehicle: ['replay', drive, '--vehicle'],
      notVehicle: ['replay', drive],
      walk: ['replay', walk, '--calibration', cal],
      walkNoGyro: ['replay', walk, '--calibration', cal, '--no-gyro'],
      walkNative: ['replay', walk, '--calibration', cal, '--rates', 'native'],
      walkBrowser: ['replay', walk, '--calibration', cal, '--rates=browser'],
      ratesUnknown: ['replay', SYN, '--rates', 'fast'],
      ratesWithoutWalks: ['report', '--rates', 'browser'],
      orientation: ['replay', walk, '--source', 'orientation', '--axis', 'camera'],
      orientationNoGyro: ['replay', walk, '--source', 'orientation', '--axis', 'camera', '--no-gyro'],
      orientationMissing: ['replay', SYN, '--source', 'orientation'],
      // An iPhone's recording: iOS's compass heading, no magnetometer.
      orientationIos: [
        'replay',
        write(
          'ios.trace.json',
          JSON.stringify({
            format: 'compass-trace',
            version: 1,
            meta: { recordedAt: '2026-06-01T00:00:00Z' },
            location: { lat: 60.2, lon: 24.6, altKm: 0 },
            magnetometer: [],
            accelerometer: [],
            compassHeading: Array.from({ length: 40 }, (_, i) => [i * 50, 100, 8, null, null]),
          }),
        ),
        '--source',
        'orientation',
      ],
      sourceUnknown: ['replay', SYN, '--source', 'compass'],
      fixedCalibration: ['replay', SYN, '--calibration', cal, '--no-calibration'],
      missingFile: ['replay', join(tmp, 'nope.trace.json')],
      badJson: ['replay', write('bad.trace.json', '{"format":')],
      badRow: ['replay', badRow],
      deep: ['replay', write('deep.trace.json', '['.repeat(200_000) + ']'.repeat(200_000))],
      hugeRow: [
        'replay',
        write(
          'huge-row.trace.json',
          JSON.stringify({
            format: 'compass-trace',
            version: 1,
            meta: { recordedAt: '2026-01-01T00:00:00Z' },
            magnetometer: [new Array(1_000_000).fill(1)],
            accelerometer: [],
          }),
        ),
      ],
      wrongTypes: [
        'replay',
        write('types.trace.json', JSON.stringify({ format: 'compass-trace', version: 1, meta: { recordedAt: 42 }, magnetometer: 'lots', accelerometer: {} })),
      ],
      calTooBig: ['replay', SYN, '--calibration', write('big-cal.json', ' '.repeat(100_000))],
      calSolver: ['replay', SYN, '--calibration', write('cal-solver.json', '{"solver": "5"}')],
      calList: ['replay', SYN, '--calibration', write('cal-list.json', '[1,2]')],
      calJson: ['replay', SYN, '--calibration', write('cal-json.json', '{')],
      calAsymmetric: [
        'replay',
        SYN,
        '--calibration',
        write(
          'cal-asym.json',
          JSON.stringify({
            ...JSON.parse(calibrationText),
            softIron: [
              [1, 0.5, 0],
              [0, 1, 0],
              [0, 0, 1],
            ],
          }),
        ),
      ],
      subcommandUnknown: ['fly'],
      optionUnknown: ['replay', SYN, '--bogus'],
      axisUnknown: ['replay', SYN, '--axis', 'sideways'],
      calibrateFlat: ['calibrate', SYN],
      calibrateHandful: ['calibrate', handful],
      reportJson: ['report', report, '--json'],
      reportTable: ['report', report],
      plot: ['plot', 'tests/traces/tyrex/nexus5_ar_nodist.trace.json.gz', '--out', join(tmp, 'walk.svg')],
      plotMissing: ['plot', join(tmp, 'nope.trace.json')],
    })),
  };
}, 600_000);

/** Bad input: exit 2, nothing on stdout, the reason on stderr in at most two lines. */
function refused(run: Run, message: RegExp): void {
  expect(run.code).toBe(2);
  expect(run.stdout).toBe('');
  expect(run.stderr).toMatch(message);
  expect(run.stderr.trim().split('\n').length).toBeLessThanOrEqual(2);
}

describe('compass declination', () => {
  it('answers for a place and date with the contract keys, and nothing on stderr', () => {
    expect(r.declination.code).toBe(0);
    const o = JSON.parse(r.declination.stdout);
    expect(Object.keys(o)).toEqual(['model', 'validFrom', 'validUntil', 'declination', 'inclination', 'totalIntensityNt', 'horizontalIntensityNt']);
    expect(o).toMatchObject({ model: 'WMM2025', validFrom: '2025-01-01', validUntil: '2030-01-01' });
    expect(o.declination).toBeCloseTo(-13.6891, 3);
    expect(r.declination.stderr).toBe('');
  });

  it('out of range (validUntil is exclusive) answers only with --extrapolate, flagged, and says so on stderr', () => {
    expect(r.declinationOutOfRange.code).toBe(0);
    expect(JSON.parse(r.declinationOutOfRange.stdout).outOfRange).toBe(true);
    expect(r.declinationOutOfRange.stderr).toMatch(/outside WMM2025/);
  });

  it('--points: a list in input order, the one out of range flagged and named on stderr', () => {
    expect(r.points.code).toBe(0);
    const list = JSON.parse(r.points.stdout);
    expect(list).toHaveLength(3);
    expect(list[0].declination).toBeGreaterThan(5);
    expect(list[1].declination).toBeLessThan(-20);
    expect(list.map((p: { outOfRange?: boolean }) => p.outOfRange === true)).toEqual([false, false, true]);
    expect(r.points.stderr).toMatch(/point 2 is outside/);
  });

  it.each([
    ['latOutside', /latitude/],
    ['latNotNumber', /--lat must be a number/],
    ['lonMissing', /--lat and --lon/],
    ['dateBad', /--date/],
  ])('bad input (%s) exits 2 with one line', (name, message) => {
    refused(r[name], message);
  });

  it('a bad points file exits 2 naming the file and point', () => {
    refused(r.pointsBad, new RegExp(`${join(tmp, 'bad-points.json').replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}: point 1: lat`));
  });
});

describe('compass replay', () => {
  it('writes one JSON line per magnetometer reading with the contract keys; the true heading is the magnetic one plus the declination; the summary on stderr', () => {
    expect(r.flat.code).toBe(0);
    const lines = jsonLines(r.flat.stdout);
    expect(lines).toHaveLength(readJson(SYN).magnetometer.length);
    for (const l of [lines[0], lines[lines.length - 1]]) expect(Object.keys(l)).toEqual(REPLAY_KEYS);
    const last = lines[lines.length - 1];
    expect(last.source).toBe('magnetometer');
    expect(last.calibration).toBe('none');
    expect(Math.abs(((last.heading! - last.magneticHeading! - last.declination! + 540) % 360) - 180)).toBeLessThan(0.01);
    // A phone that only lies flat gives the background calibration nothing to fit.
    expect(r.flat.stderr).toMatch(/calibration at the end: none/);
  });

  it('reads gzipped traces: the same output as the plain file', () => {
    expect(r.gzipped.code).toBe(0);
    expect(r.gzipped.stdout).toBe(r.flat.stdout);
  });

  it('--axis: auto names the direction it picked (screen-up flat, camera upright); a forced one is used on every line; an unknown one exits 2', () => {
    const axes = (run: Run) => new Set(jsonLines(run.stdout).map((l) => l.axis));
    expect(axes(r.flat)).toEqual(new Set(['screen-up']));
    expect(axes(r.upright)).toEqual(new Set(['camera']));
    expect(r.uprightForced.code).toBe(0);
    expect(axes(r.uprightForced)).toEqual(new Set(['screen-up']));
    refused(r.axisUnknown, /--axis must be auto, screen-up or camera/);
  });

  it('a trace without location gives magnetic headings only, and says why on stderr', () => {
    expect(r.noLocation.code).toBe(0);
    const last = jsonLines(r.noLocation.stdout).pop()!;
    expect(last.heading).toBeNull();
    expect(last.declination).toBeNull();
    expect(typeof last.magneticHeading).toBe('number');
    expect(r.noLocation.stderr).toMatch(/no location/);
  });

  it('--vehicle: with geolocation rows at driving speed the lines switch to source "gnss" and the course; without it they stay "magnetometer"', () => {
    expect(r.vehicle.code).toBe(0);
    const last = jsonLines(r.vehicle.stdout).pop()!;
    expect(last.source).toBe('gnss');
    expect(last.heading).toBe(135);
    expect(jsonLines(r.notVehicle.stdout).every((l) => l.source === 'magnetometer')).toBe(true);
  });

  it('--calibration starts from a saved calibration, --no-calibration keeps it fixed (and says so); --no-gyro leaves the gyroscope out, one line per magnetometer reading either way', () => {
    const walk = readJson(join(tmp, 'walk.trace.json'));
    for (const run of [r.walk, r.walkNoGyro]) {
      expect(run.code).toBe(0);
      expect(jsonLines(run.stdout)).toHaveLength(walk.magnetometer.length);
    }
    expect(jsonLines(r.walk.stdout)[0].calibration).toBe('good');
    // The gyroscope changes the headings (how much closer they are is measured in-process).
    expect(r.walkNoGyro.stdout).not.toBe(r.walk.stdout);
    expect(r.fixedCalibration.code).toBe(0);
    expect(jsonLines(r.fixedCalibration.stdout)[0].calibration).toBe('good');
    expect(r.fixedCalibration.stderr).toMatch(/background calibration off/);
  });

  it('--rates browser: the trace as Chrome delivers it, one line per delivered magnetometer reading (10 Hz at most, own stamps); --rates native is the default, byte for byte; anything else exits 2', () => {
    const walk = readJson(join(tmp, 'walk.trace.json'));
    expect(r.walkNative.code).toBe(0);
    expect(r.walkNative.stdout).toBe(r.walk.stdout);
    expect(r.walkBrowser.code).toBe(0);
    const lines = jsonLines(r.walkBrowser.stdout);
    const stamps = new Set((walk.magnetometer as number[][]).map((row) => Math.round(row[0] * 1000) / 1000));
    const spanS = (lines[lines.length - 1].t - lines[0].t) / 1000;
    // The recording's iPhone magnetometer runs at about 25 Hz; at the browser's rate, at most 10 a second.
    expect(walk.magnetometer.length / spanS).toBeGreaterThan(20);
    // (One poll every 100 ms from the first reading; the last delivered may be up to 100 ms before its poll.)
    expect(lines.length).toBeLessThanOrEqual(Math.floor(spanS * 10) + 2);
    expect(lines.length).toBeGreaterThan(spanS * 9);
    for (const l of lines) {
      expect(Object.keys(l)).toEqual(REPLAY_KEYS);
      expect(stamps.has(l.t)).toBe(true);
    }
    refused(r.ratesUnknown, /--rates must be native or browser, got "fast"/);
    refused(r.ratesWithoutWalks, /--rates goes with --walks/);
  });

  it('--source orientation: one line per orientation row, calibration "none", source "orientation", the gyroscope fused unless --no-gyro; a trace without the stream, or another source, exits 2', () => {
    const rows = readJson(join(tmp, 'walk.trace.json')).orientation.length;
    for (const run of [r.orientation, r.orientationNoGyro]) {
      expect(run.code).toBe(0);
      const lines = jsonLines(run.stdout);
      expect(lines).toHaveLength(rows);
      for (const l of [lines[0], lines[lines.length - 1]]) {
        expect(Object.keys(l)).toEqual(REPLAY_KEYS);
        expect(l.calibration).toBe('none');
        expect(l.source).toBe('orientation');
      }
    }
    expect(r.orientation.stderr).toMatch(/with the gyroscope fused/);
    expect(r.orientationNoGyro.stderr).toMatch(/orientation alone/);
    expect(r.orientationNoGyro.stdout).not.toBe(r.orientation.stdout);
    refused(r.orientationMissing, /orientation or a compassHeading stream/);
    // An iPhone's trace: one line per compassHeading row, iOS's magnetic heading turned to true north by the model.
    expect(r.orientationIos.code).toBe(0);
    const ios = jsonLines(r.orientationIos.stdout);
    expect(ios).toHaveLength(40);
    const last = ios[ios.length - 1];
    expect(last.source).toBe('orientation');
    expect(last.magneticHeading).toBeCloseTo(100, 1);
    expect(last.accuracyDeg).toBeGreaterThanOrEqual(8);
    expect(last.heading).toBeCloseTo(100 + (last.declination as number), 1);
    refused(r.sourceUnknown, /--source must be raw or orientation/);
  });

  it.each([
    ['missingFile', /nope\.trace\.json: cannot read/],
    ['badJson', /bad\.trace\.json: not valid JSON/],
    ['badRow', /row\.trace\.json: accelerometer row 7: expected 4 values, got 2/],
    ['deep', /deep\.trace\.json: (not valid JSON|a trace must be a JSON object)/],
    ['hugeRow', /huge-row\.trace\.json: magnetometer row 0: expected 4 values/],
    ['wrongTypes', /types\.trace\.json: meta\.recordedAt/],
  ])('a bad trace (%s) exits 2 naming the file', (name, message) => {
    refused(r[name], message);
  });

  it.each([
    ['calTooBig', /too large for a calibration/],
    ['calSolver', /solver must be/],
    ['calList', /must be a JSON object/],
    ['calJson', /not valid JSON/],
    ['calAsymmetric', /symmetric/],
  ])('a bad calibration file (%s) exits 2 with the reason', (name, message) => {
    refused(r[name], message);
  });

  it('an unknown subcommand or option exits 2', () => {
    // (An unknown subcommand is followed by the usage.)
    expect(r.subcommandUnknown.code).toBe(2);
    expect(r.subcommandUnknown.stdout).toBe('');
    expect(r.subcommandUnknown.stderr).toMatch(/unknown subcommand "fly"\nusage: compass/);
    expect(r.optionUnknown.code).toBe(2);
    expect(r.optionUnknown.stdout).toBe('');
    expect(r.optionUnknown.stderr).toMatch(/bogus/);
  });
});

describe('compass calibrate', () => {
  it('writes one object with the contract keys (the fit itself is checked in tests/traces/recorded.test.ts)', () => {
    expect(r.calibrate.code).toBe(0);
    expect(r.calibrate.stdout.trim().split('\n')).toHaveLength(1);
    const o = JSON.parse(r.calibrate.stdout);
    expect(Object.keys(o)).toEqual(CALIBRATION_KEYS);
    expect(['4', '7', '10']).toContain(o.solver);
    expect(o.offset).toHaveLength(3);
    expect(o.softIron.map((row: number[]) => row.length)).toEqual([3, 3, 3]);
    expect(o.coverage).toBeGreaterThanOrEqual(0);
    expect(o.coverage).toBeLessThanOrEqual(1);
    expect(r.calibrate.stderr).toMatch(/-parameter fit on \d+ samples/);
  });

  it('degenerate data exits 2 with the reason: a phone that only lay flat, a handful of readings', () => {
    refused(r.calibrateFlat, /cannot calibrate: .*(not diverse|too few)/);
    refused(r.calibrateHandful, /too few samples/);
  });
});

describe('compass report and plot', () => {
  it('report DIR: a row per trace of DIR/index.json, in its order, as JSON with --json and as a table without', () => {
    expect(r.reportJson.code).toBe(0);
    const rows = JSON.parse(r.reportJson.stdout) as Array<{ trace: string; truth: boolean; maeFusedDeg: number | null; maeNoGyroDeg: number | null }>;
    expect(rows.map((x) => x.trace)).toEqual(['flat.trace.json', 'upright.trace.json']);
    // Synthetic traces carry their truth but no gyroscope: a figure without it, none fused.
    for (const row of rows) {
      expect(row.truth).toBe(true);
      expect(row.maeFusedDeg).toBeNull();
      expect(typeof row.maeNoGyroDeg).toBe('number');
    }
    expect(r.reportTable.code).toBe(0);
    expect(r.reportTable.stdout).toMatch(/^\| trace \| heading MAE, gyroscope fused/);
  });

  it('plot: an SVG with the heading (truth and peer too), field strength, dip and the samples before and after calibration; a missing file exits 2', () => {
    expect(r.plot.code).toBe(0);
    const svg = readFileSync(join(tmp, 'walk.svg'), 'utf8');
    expect(svg.startsWith('<svg')).toBe(true);
    for (const t of ['Heading', 'truth', 'x-io Fusion (peer)', 'Field strength', 'Dip angle', 'Magnetometer samples, raw', 'Calibrated (10-parameter fit'])
      expect(svg).toContain(t);
    expect(r.plotMissing.code).toBe(2);
    expect(r.plotMissing.stderr).toMatch(/nope\.trace\.json/);
  });
});
