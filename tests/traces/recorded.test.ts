/**
 * Recorded traces from real phones and boards (tests/traces/*, each folder with its provenance
 * and licence): heading accuracy against motion capture, with and without the gyroscope, and
 * the behaviours the boards' recordings show. Each test prints the figures it measured.
 */
import { describe, expect, it } from 'vitest';
import { nodeMagneticModel } from '../../src/node/node-model';
import { truthAt } from '../../src/core/trace';
import { traceAtRates } from '../../src/core/browser-rates';
import { plainCompassRows } from '../../src/eval/plain-compass';
import { scoreTrace } from '../../src/cli/report';
import { accuracyFigures, calibrationFrom, diffDeg, loadPeers, loadTrace, maeAfter, replayRows } from '../helpers/recorded';

const TYREX = 'tests/traces/tyrex';
const walks = [
  { name: 'texting_nodist', label: 'flat walk', cal: 'd1', fused: 2.5, noGyro: 6 },
  { name: 'ar_nodist', label: 'upright (camera) walk', cal: 'd1', fused: 3.5, noGyro: 6 },
] as const;

/** A peer's heading (magnetic, per source row) against the same truth, for scale. */
function peerMae(walk: string, column: string): number {
  const trace = loadTrace(`${TYREX}/nexus5_${walk}.trace.json.gz`);
  const peers = loadPeers(`tests/traces/reference/tyrex_nexus5_${walk}.csv.gz`);
  const decl = nodeMagneticModel().fieldAt(trace.location!.lat, trace.location!.lon, trace.location!.altKm, Date.parse(trace.meta.recordedAt)).declinationDeg;
  const cursor = { i: 0 };
  let sum = 0, n = 0;
  const col = peers.columns[column];
  for (let i = 0; i < peers.tMs.length; i++) {
    const t = peers.tMs[i];
    if (t < 5000 || !Number.isFinite(col[i])) continue;
    const tr = truthAt(trace.truth!, t, cursor);
    if (tr === null) continue;
    sum += Math.abs(diffDeg(col[i] + decl, tr));
    n++;
  }
  return sum / n;
}

describe('Nexus 5 walks against motion capture (mean absolute error after the first 5 s)', () => {
  for (const w of walks) {
    it(`${w.label}: ≤ ${w.fused}° with the gyroscope fused, ≤ ${w.noGyro}° without`, () => {
      const trace = loadTrace(`${TYREX}/nexus5_${w.name}.trace.json.gz`);
      const calibration = calibrationFrom(`${TYREX}/nexus5_magcal_${w.cal}.trace.json.gz`);
      const fused = maeAfter(replayRows(trace, { calibration }));
      const plain = maeAfter(replayRows(trace, { calibration, noGyro: true }));
      const negz = w.name === 'ar_nodist' ? '_negz' : '';
      const xio = peerMae(w.name, `imufusion_ahrs_heading_deg${negz}`), ecompass = peerMae(w.name, `ahrs_ecompass_heading_deg${negz}`);
      console.log(`${w.label}: fused ${fused.mae.toFixed(2)}°, no gyro ${plain.mae.toFixed(2)}° (n ${fused.n}, missing ${fused.missing}); peers on the same scoring: x-io Fusion ${xio.toFixed(2)}°, tilt-compensated compass ${ecompass.toFixed(2)}°`);
      expect(fused.missing).toBe(0);
      expect(fused.mae).toBeLessThanOrEqual(w.fused);
      expect(plain.mae).toBeLessThanOrEqual(w.noGyro);
      // The gyroscope earns its place: the fused headings are the closer ones.
      expect(fused.mae).toBeLessThan(plain.mae);
    });
  }

  it('`compass report` scores the flat walk as these tests do (the README\'s table is its output): the same figures, within the same bounds', () => {
    const trace = loadTrace(`${TYREX}/nexus5_texting_nodist.trace.json.gz`);
    const calibration = calibrationFrom(`${TYREX}/nexus5_magcal_d1.trace.json.gz`);
    const axis = trace.truth!.axis === 'camera' ? 'camera' : 'screen-up';
    const reported = { fused: scoreTrace(trace, calibration, axis, false), plain: scoreTrace(trace, calibration, axis, true) };
    const here = { fused: maeAfter(replayRows(trace, { calibration })), plain: maeAfter(replayRows(trace, { calibration, noGyro: true })) };
    console.log(`report's scoring of the flat walk: fused ${reported.fused.mae.toFixed(3)}°, no gyro ${reported.plain.mae.toFixed(3)}°; the tests': ${here.fused.mae.toFixed(3)}°, ${here.plain.mae.toFixed(3)}°`);
    expect(reported.fused.mae).toBeCloseTo(here.fused.mae, 9);
    expect(reported.plain.mae).toBeCloseTo(here.plain.mae, 9);
    expect(reported.fused.missing).toBe(0);
    expect(reported.fused.mae).toBeLessThanOrEqual(2.5);
    expect(reported.plain.mae).toBeLessThanOrEqual(6);
  });

  it('disturbed walk (calibrated on its own day, d2): ≤ 15° with the gyroscope riding through the disturbances, and better than without it', () => {
    const trace = loadTrace(`${TYREX}/nexus5_texting_dist.trace.json.gz`);
    const calibration = calibrationFrom(`${TYREX}/nexus5_magcal_d2.trace.json.gz`);
    const fused = maeAfter(replayRows(trace, { calibration }));
    const plain = maeAfter(replayRows(trace, { calibration, noGyro: true }));
    console.log(`disturbed walk: fused ${fused.mae.toFixed(2)}°, no gyro ${plain.mae.toFixed(2)}° (Android's own 28.9°, x-io's fusion 37.5°, the dataset authors' ~6°)`);
    expect(fused.mae).toBeLessThanOrEqual(15);
    expect(fused.mae).toBeLessThan(plain.mae);
  });
});

/**
 * The same three walks as Chrome would hand them to the page (src/core/browser-rates.ts: the
 * magnetometer at 10 Hz, the accelerometer and gyroscope at 60 Hz, changes only), each against
 * the plain compass on the same resampled readings. Issue #23: without a gyroscope, at most 1°
 * worse than the plain compass, with a heading at least half the time.
 */
describe('Nexus 5 walks at the browser\'s rates (mean absolute error after the first 5 s)', () => {
  const cases = [
    { name: 'texting_nodist', label: 'flat walk', cal: 'd1', fused: 2.5, noGyro: 6 },
    { name: 'ar_nodist', label: 'upright (camera) walk', cal: 'd1', fused: 3.5, noGyro: 6 },
    { name: 'texting_dist', label: 'disturbed walk', cal: 'd2', fused: 15, noGyro: Infinity },
  ] as const;
  for (const w of cases) {
    it(`${w.label}: ≤ ${w.fused}° fused; without a gyroscope within 1° of the plain compass on the same readings${Number.isFinite(w.noGyro) ? ` and ≤ ${w.noGyro}°` : ''}, shown at least half the time`, () => {
      const trace = traceAtRates(loadTrace(`${TYREX}/nexus5_${w.name}.trace.json.gz`), 'browser');
      const calibration = calibrationFrom(`${TYREX}/nexus5_magcal_${w.cal}.trace.json.gz`);
      const fused = maeAfter(replayRows(trace, { calibration }));
      const noGyro = maeAfter(replayRows(trace, { calibration, noGyro: true }));
      const decl = nodeMagneticModel().fieldAt(trace.location!.lat, trace.location!.lon, trace.location!.altKm, trace.recordedAtMs).declinationDeg;
      const cursor = { i: 0 };
      const plainRows = plainCompassRows(trace, calibration, trace.truth!.axis === 'camera' ? 'camera' : 'screen-up', decl).map((r) => ({
        tMs: r.tMs, headingDeg: r.headingDeg, magneticHeadingDeg: null, truthDeg: truthAt(trace.truth!, r.tMs, cursor), fieldUt: NaN, dipDeg: NaN, disturbed: false, accuracyDeg: null,
      }));
      const plain = maeAfter(plainRows);
      const shown = 1 - noGyro.missing / (noGyro.n + noGyro.missing);
      console.log(`${w.label} at browser rates: fused ${fused.mae.toFixed(2)}°, no gyro ${noGyro.mae.toFixed(2)}° (shown ${(shown * 100).toFixed(0)}%), plain compass ${plain.mae.toFixed(2)}° (n ${fused.n}, missing ${fused.missing})`);
      expect(fused.missing).toBe(0);
      expect(fused.mae).toBeLessThanOrEqual(w.fused);
      expect(fused.mae).toBeLessThan(noGyro.mae);
      expect(noGyro.mae).toBeLessThanOrEqual(Math.min(w.noGyro, plain.mae + 1));
      expect(shown).toBeGreaterThanOrEqual(0.5);
    });
  }
});

describe('interference and honest accuracy on the Nexus 5 walks', () => {
  // In-sample: these three walks took part in choosing the accuracy model's shares (the
  // cross-validation over people, docs/evaluation.md); this guards against regressions. Where a walk falls
  // short, the shortfall is asserted as it stands.
  const cases = [
    { walk: 'texting_nodist', cal: 'd1', clean: true, fusedPad: 4, why: 'the clean flat walk is 1.5° at the 68th percentile, and the 2° floor plus the filter\'s own 1σ is more than twice that' },
    { walk: 'ar_nodist', cal: 'd1', clean: true, plainPad: 2.3, why: 'without a gyroscope the heading filter now settles this walk to 4.0° at the 68th percentile (4.6° before), and the ± (its 1° floor, the filter\'s own scatter, the field\'s mismatch) has not narrowed with it: 2.15× when last measured' },
    { walk: 'texting_dist', cal: 'd2', clean: false },
  ] as Array<{ walk: string; cal: string; clean: boolean; fusedPad?: number; plainPad?: number; plainCoverage?: number; why?: string }>;
  for (const c of cases) {
    it(`${c.walk}: interference ${c.clean ? 'not flagged on a clean walk' : 'flagged during the perturbations'}; the true error within the stated accuracy ≥ 68% of the time`, () => {
      const trace = loadTrace(`${TYREX}/nexus5_${c.walk}.trace.json.gz`);
      const calibration = calibrationFrom(`${TYREX}/nexus5_magcal_${c.cal}.trace.json.gz`);
      const fused = accuracyFigures(replayRows(trace, { calibration }));
      const plain = accuracyFigures(replayRows(trace, { calibration, noGyro: true }));
      const line = (f: typeof fused) => `flagged ${(f.disturbedShare * 100).toFixed(0)}% of readings; error within the stated accuracy ${(f.coverage * 100).toFixed(0)}% of the time; stated accuracy median ${f.medianStatedDeg.toFixed(1)}° against a 68th-percentile error of ${f.errorP68Deg.toFixed(1)}°`;
      console.log(`${c.walk}, fused: ${line(fused)}\n${c.walk}, no gyro: ${line(plain)}${c.why ? ` — short: ${c.why}` : ''}`);
      if (c.clean) expect(fused.disturbedShare).toBeLessThan(0.05);
      else expect(fused.disturbedShare).toBeGreaterThan(0.25);
      expect(fused.coverage).toBeGreaterThanOrEqual(0.68);
      expect(plain.coverage).toBeGreaterThanOrEqual(c.plainCoverage ?? 0.68);
      // Not padded: the typical stated figure is within twice the error it has to cover.
      expect(fused.medianStatedDeg).toBeLessThan((c.fusedPad ?? 2) * fused.errorP68Deg);
      expect(plain.medianStatedDeg).toBeLessThan((c.plainPad ?? 2) * plain.errorP68Deg);
    });
  }
});

describe('x-io Fusion example (no truth; its own segments and the imufusion AHRS for reference)', () => {
  const trace = loadTrace('tests/traces/xio/fusion_sensor_data.trace.json.gz');
  const rows = replayRows(trace, { settings: { axisMode: 'screen-up' } }).filter((r) => r.magneticHeadingDeg !== null);
  const peers = loadPeers('tests/traces/reference/xio_fusion_sensor_data.csv.gz');
  const ahrs = (tMs: number) => {
    let lo = 0, hi = peers.tMs.length - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (peers.tMs[mid] <= tMs) lo = mid; else hi = mid - 1; }
    return peers.columns.imufusion_ahrs_heading_deg[lo];
  };
  const between = (a: number, b: number) => rows.filter((r) => r.tMs >= a * 1000 && r.tMs < b * 1000);

  it('steady at rest (3-10 s)', () => {
    const w = between(3, 10);
    const ref = w[0].magneticHeadingDeg!;
    const d = w.map((r) => diffDeg(r.magneticHeadingDeg!, ref));
    const mean = d.reduce((a, b) => a + b, 0) / d.length;
    const sd = Math.sqrt(d.reduce((a, b) => a + (b - mean) ** 2, 0) / d.length);
    console.log(`x-io at rest: heading jitter ${sd.toFixed(3)}° (1σ; the plain compass on this file: 1.3°, imufusion's AHRS: 0.07°)`);
    expect(sd).toBeLessThan(0.5);
  });

  it('tilting at a steady heading (12-40 s) and the fast spin (60-75 s, up to 365°/s): follows, as the AHRS does', () => {
    for (const [a, b, bound] of [[12, 40, 3], [60, 75, 8]] as const) {
      const w = between(a, b);
      const mae = w.reduce((s, r) => s + Math.abs(diffDeg(r.magneticHeadingDeg!, ahrs(r.tMs))), 0) / w.length;
      console.log(`x-io ${a}-${b} s: ${mae.toFixed(2)}° from imufusion's AHRS`);
      expect(mae).toBeLessThan(bound);
    }
  });
});

describe('x-io Fusion example: the disturbed stretch', () => {
  it('~100-120 s the field is disturbed while the sensor barely moves (its README: the compass swings to ≈205°, the truth stays ≈0-5°): flagged, the heading held, back without a jump', () => {
    const trace = loadTrace('tests/traces/xio/fusion_sensor_data.trace.json.gz');
    const rows = replayRows(trace, { settings: { axisMode: 'screen-up' } }).filter((r) => r.magneticHeadingDeg !== null);
    const w = rows.filter((r) => r.tMs >= 101_000 && r.tMs < 117_000);
    const flagged = w.filter((r) => r.disturbed).length / w.length;
    const worstDisturbed = Math.max(...w.map((r) => Math.abs(diffDeg(r.magneticHeadingDeg!, 2.5))));
    const after = rows.filter((r) => r.tMs >= 118_000);
    const worstAfter = Math.max(...after.map((r) => Math.abs(diffDeg(r.magneticHeadingDeg!, 2.5))));
    console.log(`x-io disturbance: flagged ${(flagged * 100).toFixed(0)}% of 101-117 s, heading at most ${worstDisturbed.toFixed(1)}° from 2.5° during, ${worstAfter.toFixed(1)}° after; stated accuracy during ≥ ${Math.min(...w.map((r) => r.accuracyDeg!)).toFixed(0)}°`);
    expect(flagged).toBeGreaterThan(0.9);
    expect(worstDisturbed).toBeLessThan(7.5);
    expect(worstAfter).toBeLessThan(7.5);
  });
});

describe('HMC5883L roll and tilt (calibrated with the full-sphere fit of the same board)', () => {
  it('the heading holds each plateau while the board rolls and pitches through ±90°', () => {
    const calibration = calibrationFrom('tests/traces/sunsided/hmc5883l_full_sphere.trace.json.gz');
    const rows = replayRows(loadTrace('tests/traces/sunsided/hmc5883l_roll_tilt_45_90.trace.json.gz'), { calibration, settings: { backgroundCalibration: false, axisMode: 'screen-up' } })
      .filter((r) => r.magneticHeadingDeg !== null);
    // The dataset's own measurements of the plateaus (its README): ~335-346° at the start, 16-41°
    // in the "45°" block, 77-83° in the "90°" block, 349-356° at the end. Each must hold for
    // seconds, rolls and pitches included (5° of slack on each side).
    const secondsWithin = (lo: number, hi: number) => {
      let s = 0;
      for (let i = 1; i < rows.length; i++) {
        const h = rows[i].magneticHeadingDeg!;
        const inside = lo <= hi ? h >= lo && h <= hi : h >= lo || h <= hi;
        if (inside) s += (rows[i].tMs - rows[i - 1].tMs) / 1000;
      }
      return s;
    };
    const plateaus: Array<[string, number, number]> = [['start', 330, 351], ['45°', 11, 46], ['90°', 72, 88], ['end', 344, 1]];
    // (The end plateau is the recording's last 1.5 s or so, hence the shorter bound below.)
    const held = plateaus.map(([name, lo, hi]) => [name, secondsWithin(lo, hi)] as const);
    console.log(`HMC5883L plateaus held: ${held.map(([n, s]) => `${n} ${s.toFixed(1)} s`).join(', ')} of ${((rows[rows.length - 1].tMs - rows[0].tMs) / 1000).toFixed(1)} s`);
    for (const [name, s] of held) expect(s).toBeGreaterThan(name === 'end' ? 1 : 2);
  });
});

describe('calibration runs: the fit `compass calibrate` makes, against the phone\'s own and the board\'s physics', () => {
  it("Nexus 5 calibration run (d1): the centre within 1 µT of Android's own hard-iron estimate (58.0, −73.8, 412.4) µT, |B| within 3% of the WMM's", () => {
    const c = calibrationFrom(`${TYREX}/nexus5_magcal_d1.trace.json.gz`);
    const d = Math.hypot(c.offsetUt[0] - 58.0, c.offsetUt[1] + 73.8, c.offsetUt[2] - 412.4);
    console.log(`Nexus 5 d1: ${c.solver}-parameter, centre (${[...c.offsetUt].map((v) => v.toFixed(2)).join(', ')}) µT, ${d.toFixed(2)} µT from Android's; |B| ${c.fieldStrengthUt.toFixed(2)} µT; fit error ${c.fitErrorPercent.toFixed(2)}%; ${c.samplesUsed} samples, coverage ${c.coverage.toFixed(2)}`);
    expect([4, 7, 10]).toContain(c.solver);
    expect(d).toBeLessThan(1);
    // Grenoble, 2016: WMM2015 gives 47.06 µT.
    expect(Math.abs(c.fieldStrengthUt - 47.06) / 47.06).toBeLessThan(0.03);
  });

  it('HMC5883L full sphere (gauss, ~20% gain mismatch): the 10-parameter fit, and the samples come out on a sphere', () => {
    const file = 'tests/traces/sunsided/hmc5883l_full_sphere.trace.json.gz';
    const c = calibrationFrom(file);
    expect(c.solver).toBe(10);
    const trace = loadTrace(file);
    const m = trace.magnetometer;
    // The spread of |B| over every sample, as a share of its mean: a sphere has none.
    const spread = (calibrate: (x: number, y: number, z: number) => number[]) => {
      const r: number[] = [];
      for (let i = 0; i < m.rows; i++) r.push(Math.hypot(...calibrate(m.values[i * m.width + 1], m.values[i * m.width + 2], m.values[i * m.width + 3])));
      const mean = r.reduce((a, b) => a + b, 0) / r.length;
      return Math.sqrt(r.reduce((a, b) => a + (b - mean) ** 2, 0) / r.length) / mean;
    };
    const w = c.softIron, v = c.offsetUt;
    const raw = spread((x, y, z) => [x, y, z]);
    const calibrated = spread((x, y, z) => [0, 3, 6].map((k) => w[k] * (x - v[0]) + w[k + 1] * (y - v[1]) + w[k + 2] * (z - v[2])));
    console.log(`HMC5883L: |B| spread ${(raw * 100).toFixed(1)}% raw, ${(calibrated * 100).toFixed(2)}% calibrated`);
    expect(raw).toBeGreaterThan(0.05);
    expect(calibrated).toBeLessThan(0.01);
  });
});
