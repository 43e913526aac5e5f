/**
 * `npm run bench`: the figures the issues ask for. Figures, never pass/fail.
 * Run on an idle machine; each figure is the best of a few repeats.
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import {
  CompassEngine,
  createHeadingFilter,
  updateHeadingFilter,
  type HeadingFilterKind,
  createTiltResult,
  tiltHeadingEuler,
  tiltHeadingVector,
  fit,
  Calibrator,
} from '../src/core';
import { nodeMagneticModel } from '../src/node/node-model';
import { createWorkerState, handle } from '../src/worker/handle';
import { READING_STRIDE, ReadingKind } from '../src/protocol/messages';
import { browserFigures } from './browser';
import { allocationFigures } from './allocation';
import { randomDistortion, tumble } from '../src/sim/tumble';
import { attitude, headingError, readings, rng, worldField } from '../src/sim/scenario';
import { holdScenarios, makeHoldTrace } from '../src/sim/hold-scenarios';
import { scoreHolds } from '../src/eval/hold-scoring';

const model = nodeMagneticModel();
const rows: Array<[string, string]> = [];
const report = (name: string, value: string) => {
  rows.push([name, value]);
  process.stderr.write(`${name}: ${value}\n`);
};

function nsPer(n: number, fn: () => void, repeats = 5): number {
  let best = Infinity;
  for (let r = 0; r < repeats; r++) {
    const t0 = process.hrtime.bigint();
    fn();
    best = Math.min(best, Number(process.hrtime.bigint() - t0) / n);
  }
  return best;
}

// Inputs: 1024 random attitudes at Espoo, as Float64Arrays (what the engine hands the tilt code).
const N_IN = 1024;
const mags: Float64Array[] = [],
  accs: Float64Array[] = [];
{
  const r = rng(1);
  const field = worldField(9.6, 74.5, 52.3);
  for (let i = 0; i < N_IN; i++) {
    const rd = readings(attitude(r.uniform() * 360, r.uniform() * 120 - 60, r.uniform() * 120 - 60), field);
    mags.push(Float64Array.from(rd.mag));
    accs.push(Float64Array.from(rd.acc));
  }
}

// --- tilt formulations ---
const out = createTiltResult();
const ITER = 2_000_000;
let sink = 0;
for (const [name, fn] of [
  ['vector (m × a)', tiltHeadingVector],
  ['AN4248 Euler', tiltHeadingEuler],
] as const) {
  const ns = nsPer(ITER, () => {
    for (let i = 0; i < ITER; i++) {
      fn(out, mags[i & 1023], accs[i & 1023], 'screen-up', 0);
      sink += out.headingDeg;
    }
  });
  report(`tilt ${name}, ns/reading`, ns.toFixed(1));
}

// --- filters: cost ---
for (const kind of ['an4248', 'adaptive'] as HeadingFilterKind[]) {
  const f = createHeadingFilter({ kind });
  const r = rng(2);
  const noise = Float64Array.from({ length: 4096 }, () => r.normal());
  let t = 0;
  const ns = nsPer(ITER, () => {
    for (let i = 0; i < ITER; i++) {
      t += 20;
      sink += updateHeadingFilter(f, t, 100 + noise[i & 4095]);
    }
  });
  report(`filter ${kind}, ns/reading`, ns.toFixed(1));
}

// --- filters: quality (jitter at rest, time to settle within 2° after a 90° turn) ---
// Heading noise per reading as the tilt compass gives it with 0.4 µT magnetometer noise:
// 1.1° at a 20 µT horizontal field (mid-latitudes), 3.2° at 7 µT (78°N).
for (const [label, noiseDeg] of [
  ['mid-latitude (1.1°/reading)', 1.1],
  ['78°N (3.2°/reading)', 3.2],
] as const) {
  for (const [rate, hz] of [
    ['50 Hz', 50],
    ['Chrome 10 Hz', 10],
  ] as const) {
    for (const kind of ['an4248', 'adaptive'] as HeadingFilterKind[]) {
      let jitter2 = 0,
        jn = 0,
        settleSum = 0,
        settleN = 0;
      for (let seed = 1; seed <= 40; seed++) {
        const f = createHeadingFilter({ kind });
        const r = rng(seed);
        const dt = 1000 / hz;
        let settled = -1;
        for (let t = 0; t < 16000; t += dt * (0.9 + 0.2 * r.uniform())) {
          // 6 s still at 0°, a 90° turn in 0.5 s, then still at 90°.
          const truth = t < 6000 ? 0 : t < 6500 ? (90 * (t - 6000)) / 500 : 90;
          const h = updateHeadingFilter(f, t, truth + noiseDeg * r.normal());
          if (t >= 3000 && t < 6000) {
            jitter2 += headingError(h, 0) ** 2;
            jn++;
          }
          if (t >= 6500) {
            if (headingError(h, 90) < 2) {
              if (settled < 0) settled = t - 6500;
            } else settled = -1;
          }
        }
        if (settled >= 0) {
          settleSum += settled;
          settleN++;
        }
      }
      report(`filter ${kind}, ${label}, ${rate}: jitter at rest (RMS, 3-6 s still) °`, Math.sqrt(jitter2 / jn).toFixed(2));
      report(
        `filter ${kind}, ${label}, ${rate}: settle within 2° after the turn ends, ms`,
        settleN === 40 ? (settleSum / settleN).toFixed(0) : `${settleN}/40 settled`,
      );
    }
  }
}

// --- whole engine: a random attitude at every reading, so with background calibration on every
// reading is a new sample and the buffer is refitted every 2 s of readings; and the same without ---
for (const background of [true, false]) {
  const e = new CompassEngine({ backgroundCalibration: background }, model);
  e.position(60.2, 24.6, 0, Date.UTC(2026, 0, 1));
  const n = 1_000_000;
  let t = 0;
  const ns = nsPer(n, () => {
    for (let i = 0; i < n; i++) {
      t += 20;
      const a = accs[i & 1023],
        m = mags[i & 1023];
      e.accelerometer(t, a[0], a[1], a[2]);
      e.magnetometer(t, m[0], m[1], m[2]);
      sink += e.state.magneticHeadingDeg ?? 0;
    }
  });
  report(`engine, one magnetometer + one accelerometer reading${background ? '' : ', background calibration off'}, ns`, ns.toFixed(0));
}

// --- the fused path: one magnetometer, one accelerometer and one gyroscope reading ---
{
  const e = new CompassEngine({ backgroundCalibration: false }, model);
  e.position(60.2, 24.6, 0, Date.UTC(2026, 0, 1));
  const field = worldField(9.6, 74.5, 52.3);
  const n = 1_000_000;
  let t = 0;
  const rd = readings(attitude(40, 5, -3), field);
  const ns = nsPer(n, () => {
    for (let i = 0; i < n; i++) {
      t += 20;
      e.gyroscope(t, 0.001, -0.002, 0.01);
      e.accelerometer(t, rd.acc[0], rd.acc[1], rd.acc[2]);
      e.magnetometer(t, rd.mag[0], rd.mag[1], rd.mag[2]);
      sink += e.state.magneticHeadingDeg ?? 0;
    }
  });
  report('engine, gyroscope fused: one magnetometer + one accelerometer + one gyroscope reading, ns', ns.toFixed(0));
}

// --- the default paths: the platform's orientation with the gyroscope beside it ---
{
  const e = new CompassEngine({ backgroundCalibration: false }, model);
  e.position(60.2, 24.6, 0, Date.UTC(2026, 0, 1));
  const n = 1_000_000;
  let t = 0;
  const h = (40 * Math.PI) / 180;
  const ns = nsPer(n, () => {
    for (let i = 0; i < n; i++) {
      t += 16;
      e.gyroscope(t, 0.001, -0.002, 0.003);
      e.orientationQuaternion(t, 0, 0, Math.sin(-h / 2), Math.cos(-h / 2), 'absolute-orientation');
      sink += e.state.magneticHeadingDeg ?? 0;
    }
  });
  report('engine, default path: one platform orientation + one gyroscope reading, ns', ns.toFixed(0));
}

// --- the engine's per-reading path: bytes allocated (heap growth + what collections freed) over 1 M steps ---
sink += allocationFigures(report, model, mags, accs);

// --- declination lookup ---
{
  const n = 2000;
  const r = rng(3);
  const ns = nsPer(
    n,
    () => {
      for (let i = 0; i < n; i++) sink += model.fieldAt(r.uniform() * 180 - 90, r.uniform() * 360 - 180, 0, Date.UTC(2026, 0, 1 + (i % 365))).declinationDeg;
    },
    3,
  );
  report('declination lookup (WMM, new place and day), µs', (ns / 1000).toFixed(1));
  const ns2 = nsPer(
    n,
    () => {
      for (let i = 0; i < n; i++) sink += model.fieldAt(60 + i * 1e-5, 25, 0, Date.UTC(2026, 0, 1)).declinationDeg;
    },
    3,
  );
  report('declination lookup (WMM, new place, same day), µs', (ns2 / 1000).toFixed(1));
}

// --- compass replay throughput, including process start, parsing and output ---
{
  const dir = mkdtempSync(join(tmpdir(), 'compass-bench-'));
  const file = join(dir, 'long.trace.json');
  const nMag = 400_000;
  const r = rng(4);
  const field = worldField(9.6, 74.5, 52.3);
  const mag: number[][] = [],
    acc: number[][] = [];
  for (let i = 0; i < nMag; i++) {
    const t = i * 20;
    const rd = readings(attitude((i / 50) % 360, 5 + r.normal(), -3 + r.normal()), field);
    mag.push([t, +(rd.mag[0] + 0.4 * r.normal()).toFixed(2), +(rd.mag[1] + 0.4 * r.normal()).toFixed(2), +(rd.mag[2] + 0.4 * r.normal()).toFixed(2)]);
    acc.push([t, +rd.acc[0].toFixed(3), +rd.acc[1].toFixed(3), +rd.acc[2].toFixed(3)]);
  }
  writeFileSync(
    file,
    JSON.stringify({
      format: 'compass-trace',
      version: 1,
      meta: { recordedAt: '2026-06-01T00:00:00Z' },
      location: { lat: 60.2, lon: 24.6, altKm: 0 },
      magnetometer: mag,
      accelerometer: acc,
    }),
  );
  let best = Infinity;
  for (let k = 0; k < 3; k++) {
    const t0 = process.hrtime.bigint();
    const res = spawnSync(process.execPath, ['bin/compass.mjs', 'replay', file], { stdio: ['ignore', 'ignore', 'ignore'] });
    if (res.status !== 0) throw new Error('replay failed');
    best = Math.min(best, Number(process.hrtime.bigint() - t0) / 1e9);
  }
  report(`compass replay, ${nMag} magnetometer + ${nMag} accelerometer readings, whole process, readings/s`, (nMag / best).toFixed(0));
}

// --- the compass command's start-up: bin/compass.mjs, a bundle built once and run by plain Node ---
{
  const run = () => {
    const t0 = process.hrtime.bigint();
    const res = spawnSync(process.execPath, ['bin/compass.mjs', 'nonsense'], { stdio: ['ignore', 'ignore', 'ignore'] });
    if (res.status !== 2) throw new Error('compass start-up: expected exit 2 for an unknown subcommand');
    return Number(process.hrtime.bigint() - t0) / 1e6;
  };
  rmSync(join('node_modules', '.compass-cli'), { recursive: true, force: true });
  const coldMs = run();
  const warm: number[] = [];
  for (let k = 0; k < 7; k++) warm.push(run());
  warm.sort((a, b) => a - b);
  report('compass command start-up, first call after a change (builds the bundle), ms', coldMs.toFixed(0));
  report('compass command start-up, every later call (median of 7), ms', warm[3].toFixed(0));
}

// --- worker: one batch (what one animation frame brings: 1 magnetometer + 4 accelerometer + 4 gyroscope readings) ---
{
  const ws = createWorkerState(model);
  handle(ws, { type: 'position', latDeg: 60.2, lonDeg: 24.6, altKm: 0, epochMs: Date.UTC(2026, 5, 1) });
  const n = 9;
  const buf = new Float64Array(n * READING_STRIDE);
  const rd = readings(attitude(40, 5, -3), worldField(9.6, 74.5, 52.3));
  let t = 0;
  const fill = () => {
    for (let i = 0; i < n; i++) {
      const kind = i === 0 ? ReadingKind.Magnetometer : i % 2 ? ReadingKind.Accelerometer : ReadingKind.Gyroscope;
      const v = kind === ReadingKind.Magnetometer ? rd.mag : kind === ReadingKind.Accelerometer ? rd.acc : [0.01, 0, 0];
      buf[i * READING_STRIDE] = kind;
      buf[i * READING_STRIDE + 1] = t += 4;
      buf[i * READING_STRIDE + 2] = v[0];
      buf[i * READING_STRIDE + 3] = v[1];
      buf[i * READING_STRIDE + 4] = v[2];
    }
  };
  const N = 20_000;
  const ns = nsPer(N, () => {
    for (let k = 0; k < N; k++) {
      fill();
      handle(ws, { type: 'readings', readings: buf, count: n });
    }
  });
  report('worker handle(), one batch of 9 readings with its state reply, µs', (ns / 1000).toFixed(2));
}

// --- calibration: solve times, the per-reading cost of the sample gate, and the buffer's memory ---
{
  const rows = tumble({ seed: 3, seconds: 1000, hz: 10, fieldUt: 48, distortion: randomDistortion(3, 60) });
  const all = new Float64Array(rows.flatMap((r) => r.raw));
  for (const solver of [4, 7, 10] as const) {
    for (const n of [100, 1000, 10_000]) {
      const reps = Math.max(3, Math.round(20_000 / n));
      const ns = nsPer(reps, () => {
        for (let k = 0; k < reps; k++) fit(solver, all, n);
      });
      report(`calibration ${solver}-parameter fit, ${n} samples, ms`, (ns / 1e6).toFixed(3));
    }
  }
  const cal = new Calibrator();
  const ns = nsPer(
    rows.length,
    () => {
      for (const r of rows) cal.add(r.tMs, r.raw[0], r.raw[1], r.raw[2], r.acc[0], r.acc[1], r.acc[2]);
    },
    3,
  );
  report('calibration sample gate + buffer, per reading, ns', ns.toFixed(0));
  report(`calibration buffer: ${cal.buffer.capacity} samples in ${cal.buffer.bins} bins, bytes`, String(cal.buffer.bytes));
  const solveNs = nsPer(10, () => {
    for (let k = 0; k < 10; k++) cal.solve(48);
  });
  report(`calibration background solve on the full buffer (${cal.buffer.size} samples, best solver with outlier refit), ms`, (solveNs / 1e6).toFixed(2));
}

// --- holds against the physical floor (issue #13): per scenario, the settled RMS and its ratio to the oracle's ---
const holdTable: string[] = [];
{
  const kinds = ['flat', 'tilted', 'steep', 'tumble', 'magnet', 'gyro'] as const;
  const byPlace = new Map<string, Record<string, string>>();
  const ratios: number[] = [];
  for (const sc of holdScenarios()) {
    const r = scoreHolds(sc, makeHoldTrace(sc, model.fieldAt), model);
    const ratio = r.rmsDeg / r.oracleRmsDeg;
    if (sc.kind !== 'gyro') ratios.push(ratio);
    const place = sc.name.slice(0, sc.name.lastIndexOf('-'));
    if (!byPlace.has(place)) byPlace.set(place, {});
    byPlace.get(place)![sc.kind] = `${r.rmsDeg.toFixed(2)}° (${ratio.toFixed(2)}×)`;
  }
  ratios.sort((a, b) => a - b);
  report(
    'holds: settled RMS over the physical floor, median / worst of the 40 without a gyroscope',
    `${ratios[ratios.length >> 1].toFixed(2)} / ${ratios[ratios.length - 1].toFixed(2)}`,
  );
  holdTable.push(`| place | ${kinds.join(' | ')} |`, `|---|${kinds.map(() => '---').join('|')}|`);
  for (const [place, cells] of byPlace) holdTable.push(`| ${place} | ${kinds.map((k) => cells[k] ?? '—').join(' | ')} |`);
}

await browserFigures(report);

process.stdout.write('\n| figure | value |\n|---|---|\n' + rows.map(([a, b]) => `| ${a} | ${b} |`).join('\n') + '\n');
process.stdout.write(
  '\nHolds: settled RMS (from 1.5 s after each turn) and its ratio to the physical floor (an oracle that knows the iron and averages everything since the hold began):\n\n' +
    holdTable.join('\n') +
    '\n',
);
if (sink === 42) process.stdout.write('\n');
