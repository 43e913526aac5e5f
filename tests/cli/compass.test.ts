/** The `compass` command as other tools call it (cli-contract.md): JSON on stdout, exit codes. */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gunzipSync, gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';

const ROOT = new URL('../../', import.meta.url).pathname;

/** The command's output: one JSON object a line. */
const jsonLines = (stdout: string) => stdout.trim().split('\n').map((l) => JSON.parse(l));
/** A gzipped trace of the project, parsed. */
const readGzTrace = (path: string) => JSON.parse(gunzipSync(readFileSync(join(ROOT, path))).toString('utf8'));

/**
 * MAE of replay lines against a trace's truth (the row in force at a line's time: rows hold until
 * the next), from 5 s after the first truth; a missing heading is an infinite error, and counted.
 */
function maeAgainstTruth(lines: Array<{ t: number; heading: number | null }>, truth: Array<[number, number | null]>): { mae: number; missing: number } {
  let i = 0, sum = 0, n = 0, missing = 0;
  for (const l of lines) {
    while (i + 1 < truth.length && truth[i + 1][0] <= l.t) i++;
    if (l.t < truth[0][0] + 5000 || truth[i][1] === null) continue;
    if (l.heading === null) missing++;
    sum += l.heading === null ? Infinity : Math.abs(((((l.heading - truth[i][1]!) % 360) + 540) % 360) - 180);
    n++;
  }
  return { mae: sum / n, missing };
}

/** The command as other tools call it: the package's `bin` (bin/compass.mjs), in a fresh process. */
function compass(...args: string[]) {
  const r = spawnSync(process.execPath, ['bin/compass.mjs', ...args], { cwd: ROOT, encoding: 'utf8', maxBuffer: 256 * 1024 * 1024 });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

const tmp = mkdtempSync(join(tmpdir(), 'compass-cli-'));
const SYN = 'tests/traces/synthetic/espoo-flat-chrome.trace.json';

describe('compass declination', () => {
  it('answers for a place and date with the contract keys', () => {
    const r = compass('declination', '--lat', '42.283', '--lon', '-71.35', '--alt-km', '1', '--date', '2028-07-04');
    expect(r.code).toBe(0);
    const o = JSON.parse(r.stdout);
    expect(Object.keys(o)).toEqual(['model', 'validFrom', 'validUntil', 'declination', 'inclination', 'totalIntensityNt', 'horizontalIntensityNt']);
    expect(o).toMatchObject({ model: 'WMM2025', validFrom: '2025-01-01', validUntil: '2030-01-01' });
    expect(o.declination).toBeCloseTo(-13.6891, 3);
  });

  it('out of range answers only with --extrapolate, flagged, and says so on stderr', () => {
    const r = compass('declination', '--lat', '45', '--lon', '5', '--date', '2030-01-01', '--extrapolate');
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout).outOfRange).toBe(true);
    expect(r.stderr).toMatch(/outside WMM2025/);
  });

  it('--points: a list in input order', () => {
    const f = join(tmp, 'points.json');
    writeFileSync(f, JSON.stringify([{ lat: 60, lon: 25, altKm: 0, date: '2026-01-01' }, { lat: -34, lon: 18, date: '2027-06-01' }]));
    const r = compass('declination', '--points', f);
    expect(r.code).toBe(0);
    const list = JSON.parse(r.stdout);
    expect(list).toHaveLength(2);
    expect(list[0].declination).toBeGreaterThan(5);
    expect(list[1].declination).toBeLessThan(-20);
  });

  it.each([
    [['--lat', '95', '--lon', '0'], /latitude/],
    [['--lat', 'abc', '--lon', '0'], /--lat must be a number/],
    [['--lat', '10'], /--lat and --lon/],
    [['--lat', '10', '--lon', '0', '--date', 'yesterday'], /--date/],
  ])('bad input %j exits 2 with one line', (args, msg) => {
    const r = compass('declination', ...(args as string[]));
    expect(r.code).toBe(2);
    expect(r.stdout).toBe('');
    expect(r.stderr).toMatch(msg);
  });

  it('a bad points file exits 2 naming the file and point', () => {
    const f = join(tmp, 'bad-points.json');
    writeFileSync(f, JSON.stringify([{ lat: 10, lon: 10 }, { lat: 'x', lon: 0 }]));
    const r = compass('declination', '--points', f);
    expect(r.code).toBe(2);
    expect(r.stderr).toContain(`${f}: point 1: lat`);
  });
});

describe('compass replay', () => {
  it('writes one JSON line per magnetometer reading with the contract keys', () => {
    const r = compass('replay', SYN);
    expect(r.code).toBe(0);
    const lines = r.stdout.trim().split('\n').map((l) => JSON.parse(l));
    const trace = JSON.parse(readFileSync(join(ROOT, SYN), 'utf8'));
    expect(lines).toHaveLength(trace.magnetometer.length);
    expect(Object.keys(lines[0])).toEqual(['t', 'heading', 'magneticHeading', 'declination', 'axis', 'calibration', 'accuracyDeg', 'disturbed', 'source']);
    const last = lines[lines.length - 1];
    expect(last.axis).toBe('screen-up');
    expect(last.source).toBe('magnetometer');
    expect(last.calibration).toBe('none');
    expect(Math.abs(((last.heading - last.magneticHeading - last.declination + 540) % 360) - 180)).toBeLessThan(0.01);
    // A phone that only lies flat gives the background calibration nothing to fit.
    expect(r.stderr).toMatch(/calibration at the end: none/);
  });

  it('--no-gyro leaves the gyroscope out: on a recorded walk, against its motion-capture truth, the fused lines are the closer ones, one line per magnetometer reading either way', () => {
    const walk = 'tests/traces/tyrex/nexus5_texting_nodist.trace.json.gz';
    const cal = join(tmp, 'd1.json');
    const c = compass('calibrate', 'tests/traces/tyrex/nexus5_magcal_d1.trace.json.gz');
    expect(c.code).toBe(0);
    writeFileSync(cal, c.stdout);
    const a = compass('replay', walk, '--calibration', cal), b = compass('replay', walk, '--calibration', cal, '--no-gyro');
    expect(a.code).toBe(0);
    expect(b.code).toBe(0);
    const la = jsonLines(a.stdout), lb = jsonLines(b.stdout);
    const trace = readGzTrace(walk);
    expect(la.length).toBe(trace.magnetometer.length);
    expect(lb.length).toBe(trace.magnetometer.length);
    const fusedScore = maeAgainstTruth(la, trace.truth.heading), plainScore = maeAgainstTruth(lb, trace.truth.heading);
    expect(fusedScore.missing).toBe(0);
    expect(plainScore.missing).toBe(0);
    const fused = fusedScore.mae, plain = plainScore.mae;
    console.log(`replay with the d1 calibration: MAE ${fused.toFixed(2)}° fused, ${plain.toFixed(2)}° with --no-gyro`);
    expect(fused).toBeLessThan(2.5);
    expect(plain).toBeLessThan(6);
    expect(fused).toBeLessThan(plain);
  });

  it('--source orientation: one line per orientation row, calibration "none", source "orientation"; with the gyroscope fused a disturbed walk is closer to the truth than the platform alone; a trace without the stream exits 2', () => {
    const walk = 'tests/traces/tyrex/Jakob_iPhone4S_Dist_AR.trace.json.gz';
    const a = compass('replay', walk, '--source', 'orientation', '--axis', 'camera'), b = compass('replay', walk, '--source', 'orientation', '--axis', 'camera', '--no-gyro');
    expect(a.code).toBe(0);
    expect(b.code).toBe(0);
    const la = jsonLines(a.stdout), lb = jsonLines(b.stdout);
    const trace = readGzTrace(walk);
    expect(la.length).toBe(trace.orientation.length);
    expect(lb.length).toBe(trace.orientation.length);
    for (const l of [la[la.length - 1], lb[lb.length - 1]]) {
      expect(Object.keys(l)).toEqual(['t', 'heading', 'magneticHeading', 'declination', 'axis', 'calibration', 'accuracyDeg', 'disturbed', 'source']);
      expect(l.calibration).toBe('none');
      expect(l.source).toBe('orientation');
    }
    const fused = maeAgainstTruth(la, trace.truth.heading).mae, alone = maeAgainstTruth(lb, trace.truth.heading).mae;
    console.log(`--source orientation on ${walk}: MAE ${fused.toFixed(2)}° with the gyroscope, ${alone.toFixed(2)}° the platform alone (the phone's own compass on the set's scoring: 25.7°)`);
    expect(alone).toBeGreaterThan(20);
    expect(fused).toBeLessThan(alone / 2);
    expect(a.stderr).toMatch(/with the gyroscope fused/);
    const none = compass('replay', SYN, '--source', 'orientation');
    expect(none.code).toBe(2);
    expect(none.stderr).toMatch(/orientation stream/);
    expect(compass('replay', SYN, '--source', 'compass').code).toBe(2);
  });

  it('--vehicle: with geolocation rows at driving speed the lines switch to source "gnss" and the course; without it they stay "magnetometer"', () => {
    const j = JSON.parse(readFileSync(join(ROOT, SYN), 'utf8'));
    const t0 = j.magnetometer[0][0], t1 = j.magnetometer[j.magnetometer.length - 1][0];
    j.geolocation = [];
    for (let t = t0; t <= t1; t += 1000) j.geolocation.push([t, j.location.lat, j.location.lon, 5, 20, 135]);
    const f = join(tmp, 'drive.trace.json');
    writeFileSync(f, JSON.stringify(j));
    const v = compass('replay', f, '--vehicle').stdout.trim().split('\n').map((l) => JSON.parse(l));
    const last = v[v.length - 1];
    expect(last.source).toBe('gnss');
    expect(last.heading).toBe(135);
    const plain = compass('replay', f).stdout.trim().split('\n').map((l) => JSON.parse(l));
    expect(plain.every((l: { source: string }) => l.source === 'magnetometer')).toBe(true);
  });

  it('reads gzipped traces', () => {
    const f = join(tmp, 'a.trace.json.gz');
    writeFileSync(f, gzipSync(readFileSync(join(ROOT, SYN))));
    const a = compass('replay', f);
    const b = compass('replay', SYN);
    expect(a.code).toBe(0);
    expect(a.stdout).toBe(b.stdout);
  });

  it('--axis forces the reference direction; auto picks screen-up flat and camera upright', () => {
    const up = 'tests/traces/synthetic/espoo-upright-camera-chrome.trace.json';
    const axes = (out: string) => new Set(out.trim().split('\n').map((l) => JSON.parse(l).axis));
    expect(axes(compass('replay', SYN).stdout)).toEqual(new Set(['screen-up']));
    expect(axes(compass('replay', up).stdout)).toEqual(new Set(['camera']));
    expect(compass('replay', up, '--axis', 'camera').stdout).toBe(compass('replay', up).stdout);
    const forced = compass('replay', up, '--axis', 'screen-up');
    expect(axes(forced.stdout)).toEqual(new Set(['screen-up']));
    // Held at 82° (top edge leaning away from the user) the top edge's shadow points where the
    // camera looks, so the forced heading agrees roughly; only past vertical would it flip.
    const last = JSON.parse(forced.stdout.trim().split('\n').pop()!);
    const cam = JSON.parse(compass('replay', up).stdout.trim().split('\n').pop()!);
    expect(Math.abs(((last.heading - cam.heading + 540) % 360) - 180)).toBeLessThan(10);
  });

  it('a trace without location gives magnetic headings only', () => {
    const j = JSON.parse(readFileSync(join(ROOT, SYN), 'utf8'));
    delete j.location;
    const f = join(tmp, 'noloc.trace.json');
    writeFileSync(f, JSON.stringify(j));
    const r = compass('replay', f);
    expect(r.code).toBe(0);
    const last = JSON.parse(r.stdout.trim().split('\n').pop()!);
    expect(last.heading).toBeNull();
    expect(last.declination).toBeNull();
    expect(typeof last.magneticHeading).toBe('number');
    expect(r.stderr).toMatch(/no location/);
  });

  it.each([
    ['missing file', () => join(tmp, 'nope.trace.json'), /nope\.trace\.json: cannot read/],
    ['bad JSON', () => { const f = join(tmp, 'bad.trace.json'); writeFileSync(f, '{"format":'); return f; }, /bad\.trace\.json: not valid JSON/],
    ['bad row', () => {
      const j = JSON.parse(readFileSync(join(ROOT, SYN), 'utf8'));
      j.accelerometer[7] = [1, 2];
      const f = join(tmp, 'row.trace.json'); writeFileSync(f, JSON.stringify(j)); return f;
    }, /row\.trace\.json: accelerometer row 7: expected 4 values, got 2/],
  ])('%s exits 2 naming the file', (_n, make, msg) => {
    const r = compass('replay', make());
    expect(r.code).toBe(2);
    expect(r.stdout).toBe('');
    expect(r.stderr).toMatch(msg);
    expect(r.stderr.trim().split('\n').length).toBeLessThanOrEqual(2);
  });

  it('hostile files are refused quickly with a message: deep nesting, a huge row, wrong types, an oversized calibration', () => {
    const deep = join(tmp, 'deep.trace.json');
    writeFileSync(deep, '['.repeat(200_000) + ']'.repeat(200_000));
    const huge = join(tmp, 'huge-row.trace.json');
    writeFileSync(huge, JSON.stringify({ format: 'compass-trace', version: 1, meta: { recordedAt: '2026-01-01T00:00:00Z' }, magnetometer: [new Array(1_000_000).fill(1)], accelerometer: [] }));
    const types = join(tmp, 'types.trace.json');
    writeFileSync(types, JSON.stringify({ format: 'compass-trace', version: 1, meta: { recordedAt: 42 }, magnetometer: 'lots', accelerometer: {} }));
    const bigCal = join(tmp, 'big-cal.json');
    writeFileSync(bigCal, ' '.repeat(100_000));
    for (const [args, msg] of [
      [['replay', deep], /deep\.trace\.json: (not valid JSON|a trace must be a JSON object)/],
      [['replay', huge], /huge-row\.trace\.json: magnetometer row 0: expected 4 values/],
      [['replay', types], /types\.trace\.json: meta\.recordedAt/],
      [['replay', SYN, '--calibration', bigCal], /too large for a calibration/],
    ] as const) {
      const t0 = Date.now();
      const r = compass(...args);
      expect(r.code).toBe(2);
      expect(r.stderr).toMatch(msg);
      expect(Date.now() - t0).toBeLessThan(10_000);
    }
  });

  it('an unknown subcommand or option exits 2', () => {
    expect(compass('fly').code).toBe(2);
    expect(compass('replay', SYN, '--bogus').code).toBe(2);
    expect(compass('replay', SYN, '--axis', 'sideways').code).toBe(2);
  });
});

describe('compass calibrate', () => {
  const KEYS = ['solver', 'offset', 'softIron', 'fieldStrength', 'fitErrorPercent', 'samplesUsed', 'coverage'];

  it("Nexus 5 calibration run (d1): the centre within 1 µT of Android's own hard-iron estimate (58.0, −73.8, 412.4) µT", () => {
    const r = compass('calibrate', 'tests/traces/tyrex/nexus5_magcal_d1.trace.json.gz');
    expect(r.code).toBe(0);
    const o = JSON.parse(r.stdout);
    expect(Object.keys(o)).toEqual(KEYS);
    expect(['4', '7', '10']).toContain(o.solver);
    const d = Math.hypot(o.offset[0] - 58.0, o.offset[1] + 73.8, o.offset[2] - 412.4);
    console.log(`Nexus 5 d1: ${o.solver}-parameter, centre (${o.offset.join(', ')}) µT, ${d.toFixed(2)} µT from Android's; |B| ${o.fieldStrength} µT; fit error ${o.fitErrorPercent}%; ${o.samplesUsed} samples, coverage ${o.coverage}`);
    expect(d).toBeLessThan(1);
    // Grenoble, 2016: WMM2015 gives 47.06 µT.
    expect(Math.abs(o.fieldStrength - 47.06) / 47.06).toBeLessThan(0.03);
  });

  it('HMC5883L full sphere (gauss, ~20% gain mismatch): comes out spherical', () => {
    const file = 'tests/traces/sunsided/hmc5883l_full_sphere.trace.json.gz';
    const r = compass('calibrate', file);
    expect(r.code).toBe(0);
    const o = JSON.parse(r.stdout);
    expect(o.solver).toBe('10');
    const trace = JSON.parse(gunzipSync(readFileSync(join(ROOT, file))).toString('utf8'));
    const radii = (cal: (v: number[]) => number[]) => {
      const n = trace.magnetometer.map((row: number[]) => Math.hypot(...cal(row.slice(1))));
      const mean = n.reduce((a: number, b: number) => a + b, 0) / n.length;
      return Math.sqrt(n.reduce((a: number, b: number) => a + (b - mean) ** 2, 0) / n.length) / mean;
    };
    const w = o.softIron as number[][];
    const calibrated = (v: number[]) => {
      const x = [v[0] - o.offset[0], v[1] - o.offset[1], v[2] - o.offset[2]];
      return w.map((row) => row[0] * x[0] + row[1] * x[1] + row[2] * x[2]);
    };
    const rawSpread = radii((v) => v), calSpread = radii(calibrated);
    console.log(`HMC5883L: |B| spread ${(rawSpread * 100).toFixed(1)}% raw, ${(calSpread * 100).toFixed(2)}% calibrated`);
    expect(rawSpread).toBeGreaterThan(0.05);
    expect(calSpread).toBeLessThan(0.01);
  });

  it('degenerate data exits 2 with the reason: a phone that only lay flat, a handful of readings', () => {
    const flat = compass('calibrate', SYN);
    expect(flat.code).toBe(2);
    expect(flat.stdout).toBe('');
    expect(flat.stderr).toMatch(/cannot calibrate: .*(not diverse|too few)/);
    const j = JSON.parse(gunzipSync(readFileSync(join(ROOT, 'tests/traces/tyrex/nexus5_magcal_d1.trace.json.gz'))).toString('utf8'));
    j.magnetometer = j.magnetometer.slice(0, 20);
    const f = join(tmp, 'handful.trace.json');
    writeFileSync(f, JSON.stringify(j));
    const few = compass('calibrate', f);
    expect(few.code).toBe(2);
    expect(few.stderr).toMatch(/too few samples/);
  });

  it('replay --calibration starts from a saved calibration; a bad file exits 2; --no-calibration keeps it fixed', () => {
    const cal = compass('calibrate', 'tests/traces/tyrex/nexus5_magcal_d1.trace.json.gz');
    const f = join(tmp, 'cal.json');
    writeFileSync(f, cal.stdout);
    const withCal = compass('replay', SYN, '--calibration', f, '--no-calibration');
    expect(withCal.code).toBe(0);
    expect(JSON.parse(withCal.stdout.trim().split('\n')[0]).calibration).toBe('good');
    expect(withCal.stderr).toMatch(/background calibration off/);
    for (const [text, msg] of [['{"solver": "5"}', /solver must be/], ['[1,2]', /must be a JSON object/], ['{', /not valid JSON/],
      [JSON.stringify({ ...JSON.parse(cal.stdout), softIron: [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]] }), /symmetric/]] as const) {
      const bad = join(tmp, 'bad-cal.json');
      writeFileSync(bad, text);
      const r = compass('replay', SYN, '--calibration', bad);
      expect(r.code).toBe(2);
      expect(r.stderr).toMatch(msg);
    }
  });
});

describe('compass report and plot', () => {
  it('report: every trace in tests/traces/index.json with the figures the tests assert', () => {
    const r = compass('report', '--json');
    expect(r.code).toBe(0);
    const rows = JSON.parse(r.stdout) as Array<{ trace: string; maeFusedDeg: number | null; maeNoGyroDeg: number | null }>;
    const index = JSON.parse(readFileSync(join(ROOT, 'tests/traces/index.json'), 'utf8')).traces;
    expect(rows.map((x) => x.trace)).toEqual(index.map((x: { file: string }) => x.file));
    const flat = rows.find((x) => x.trace.includes('texting_nodist'))!;
    expect(flat.maeFusedDeg!).toBeLessThanOrEqual(2.5);
    expect(flat.maeNoGyroDeg!).toBeLessThanOrEqual(6);
    const md = compass('report');
    expect(md.stdout).toMatch(/^\| trace \| heading MAE, gyroscope fused/);
  });

  it('plot: an SVG with the heading (truth and peer too), field strength, dip and the samples before and after calibration', () => {
    const out = join(tmp, 'walk.svg');
    const r = compass('plot', 'tests/traces/tyrex/nexus5_ar_nodist.trace.json.gz', '--out', out);
    expect(r.code).toBe(0);
    const svg = readFileSync(out, 'utf8');
    expect(svg.startsWith('<svg')).toBe(true);
    for (const t of ['Heading', 'truth', 'x-io Fusion (peer)', 'Field strength', 'Dip angle', 'Magnetometer samples, raw', 'Calibrated (10-parameter fit']) expect(svg).toContain(t);
    expect(compass('plot', join(tmp, 'nope.trace.json')).code).toBe(2);
  });
});
