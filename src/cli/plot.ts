/**
 * `compass plot FILE [--out FILE.svg] [--calibration CAL.json]`: one SVG with the heading over
 * time (the truth and the peer headings too, when tests/traces/index.json knows them), the field
 * strength and dip over time, and the magnetometer samples before and after calibration (three
 * projections each, with the fitted sphere). Written by hand: a plot needs lines, dots and text.
 */
import { existsSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, relative } from 'node:path';
import { gunzipSync } from 'node:zlib';
import { applyCalibration, type MagCalibration, CompassEngine, replayTrace, truthAt } from '../core';
import { parseCliArgs } from './args';
import { nodeMagneticModel } from '../node/node-model';
import { fitCalibration } from '../node/fit-calibration';
import { readIndex } from './traces-index';
import type { StdoutWriter } from './stdout-writer';
import { BadInput, loadCalibrationFile, loadTraceFile } from '../node/trace-file';
import { fileProblem } from '../node/bad-input';
import { readCapped } from '../node/read-capped';

type Series = { name: string; colour: string; points: Array<[number, number | null]>; dots?: boolean };

const W = 1000,
  PAD = 48;

function lineChart(y0: number, h: number, title: string, unit: string, series: Series[], opts: { yMin?: number; yMax?: number; wrap?: boolean } = {}): string {
  const all = series.flatMap((s) => s.points.filter((p) => p[1] !== null) as Array<[number, number]>);
  if (all.length === 0) return '';
  const tMin = Math.min(...all.map((p) => p[0])),
    tMax = Math.max(...all.map((p) => p[0]));
  const vMin = opts.yMin ?? Math.min(...all.map((p) => p[1])),
    vMax = opts.yMax ?? Math.max(...all.map((p) => p[1]));
  const x = (t: number) => PAD + ((t - tMin) / Math.max(1, tMax - tMin)) * (W - 2 * PAD);
  const y = (v: number) => y0 + h - ((v - vMin) / Math.max(1e-9, vMax - vMin)) * h;
  let svg = `<text x="${PAD}" y="${y0 - 8}" class="t">${title}</text>`;
  svg += `<rect x="${PAD}" y="${y0}" width="${W - 2 * PAD}" height="${h}" class="frame"/>`;
  for (const v of [vMin, (vMin + vMax) / 2, vMax]) svg += `<text x="${PAD - 4}" y="${y(v) + 4}" class="ax" text-anchor="end">${v.toFixed(0)}${unit}</text>`;
  for (let k = 0; k <= 5; k++) {
    const t = tMin + ((tMax - tMin) * k) / 5;
    svg += `<text x="${x(t)}" y="${y0 + h + 14}" class="ax" text-anchor="middle">${(t / 1000).toFixed(0)} s</text>`;
  }
  series.forEach((s, i) => {
    svg += `<text x="${W - PAD - 160}" y="${y0 + 14 + 14 * i}" class="ax" fill="${s.colour}">— ${s.name}</text>`;
    if (s.dots) {
      svg += s.points
        .filter((p) => p[1] !== null)
        .map((p) => `<circle cx="${x(p[0]).toFixed(1)}" cy="${y(p[1]!).toFixed(1)}" r="1" fill="${s.colour}"/>`)
        .join('');
      return;
    }
    let d = '',
      prev: number | null = null;
    for (const [t, v] of s.points) {
      // Break the line at gaps, and (for headings) where it wraps across 0/360.
      if (v === null || (opts.wrap && prev !== null && Math.abs(v - prev) > 180)) {
        prev = v;
        if (v === null) continue;
        d += `M${x(t).toFixed(1)},${y(v).toFixed(1)}`;
        continue;
      }
      d += `${d === '' || prev === null ? 'M' : 'L'}${x(t).toFixed(1)},${y(v).toFixed(1)}`;
      prev = v;
    }
    svg += `<path d="${d}" fill="none" stroke="${s.colour}" stroke-width="1"/>`;
  });
  return svg;
}

/** Three projections of the samples; calibrated ones (radius given) are drawn about the origin, where the fitted sphere is. */
function sphereViews(y0: number, title: string, samples: Float64Array, n: number, radius: number | null): string {
  const size = 200;
  let svg = `<text x="${PAD}" y="${y0 - 8}" class="t">${title}</text>`;
  let cx = 0,
    cy = 0,
    cz = 0;
  if (radius === null) {
    for (let i = 0; i < n; i++) {
      cx += samples[3 * i];
      cy += samples[3 * i + 1];
      cz += samples[3 * i + 2];
    }
    cx /= n;
    cy /= n;
    cz /= n;
  }
  let r = radius ?? 0;
  for (let i = 0; i < n; i++) r = Math.max(r, Math.abs(samples[3 * i] - cx), Math.abs(samples[3 * i + 1] - cy), Math.abs(samples[3 * i + 2] - cz));
  const views: Array<[string, number, number]> = [
    ['x–y', 0, 1],
    ['x–z', 0, 2],
    ['y–z', 1, 2],
  ];
  const centre = [cx, cy, cz];
  views.forEach(([name, a, b], k) => {
    const ox = PAD + k * (size + 40) + size / 2,
      oy = y0 + size / 2;
    const s = (size / 2 - 6) / r;
    svg += `<rect x="${ox - size / 2}" y="${y0}" width="${size}" height="${size}" class="frame"/><text x="${ox}" y="${y0 + size + 14}" class="ax" text-anchor="middle">${name} (µT, centre ${centre[a].toFixed(0)}, ${centre[b].toFixed(0)})</text>`;
    if (radius) svg += `<circle cx="${ox}" cy="${oy}" r="${(radius * s).toFixed(1)}" fill="none" stroke="#ffb000" stroke-width="1"/>`;
    for (let i = 0; i < n; i++)
      svg += `<circle cx="${(ox + (samples[3 * i + a] - centre[a]) * s).toFixed(1)}" cy="${(oy - (samples[3 * i + b] - centre[b]) * s).toFixed(1)}" r="1.2" fill="#3d7dd8"/>`;
  });
  return svg;
}

export function plotSvg(file: string, calibrationFile?: string): string {
  const trace = loadTraceFile(file);
  // Pairings and peers, when the file is one of tests/traces/.
  let entry: ReturnType<typeof readIndex>[number] | undefined;
  let dir = dirname(file);
  for (let up = 0; up < 3 && !entry; up++, dir = dirname(dir)) {
    if (!existsSync(join(dir, 'index.json'))) continue;
    const rel = relative(dir, file);
    entry = readIndex(dir).find((e) => e.file === rel);
    if (entry) break;
  }
  let calibration: MagCalibration | null = calibrationFile ? loadCalibrationFile(calibrationFile) : null;
  if (!calibration && entry?.calibration) calibration = fitCalibration(loadTraceFile(join(dir, entry.calibration))).calibration;
  const e = new CompassEngine({ axisMode: entry?.axis ?? (trace.truth?.axis === 'camera' ? 'camera' : 'auto') }, nodeMagneticModel());
  if (calibration) e.setCalibration(calibration);
  const ours: Array<[number, number | null]> = [],
    truth: Array<[number, number | null]> = [],
    field: Array<[number, number | null]> = [],
    dip: Array<[number, number | null]> = [];
  const cursor = { i: 0 };
  replayTrace(trace, e, (s) => {
    ours.push([s.tMs, s.headingDeg ?? s.magneticHeadingDeg]);
    if (trace.truth) truth.push([s.tMs, truthAt(trace.truth, s.tMs, cursor)]);
    field.push([s.tMs, s.fieldUt]);
    dip.push([s.tMs, s.dipDeg]);
  });
  const decl = e.state.declinationDeg ?? 0;
  const heading: Series[] = [{ name: e.state.declinationDeg === null ? 'this compass (magnetic)' : 'this compass', colour: '#d03030', points: ours }];
  if (trace.truth) heading.unshift({ name: 'truth', colour: '#000000', points: truth });
  if (entry?.peers) {
    const peers = join(dir, entry.peers);
    let lines: string[];
    try {
      lines = gunzipSync(readCapped(peers, 64 << 20, 'a peer file'), { maxOutputLength: 256 << 20 })
        .toString('utf8')
        .trim()
        .split('\n');
    } catch (e) {
      if (e instanceof BadInput) throw e;
      throw new BadInput(`${peers}: not a readable gzipped CSV (${(e as Error).message})`);
    }
    const head = lines[0].split(',');
    const col = head.indexOf(`imufusion_ahrs_heading_deg${entry.peerSuffix ?? ''}`);
    if (col > 0) {
      const pts: Array<[number, number | null]> = [];
      for (let i = 1; i < lines.length; i += 4) {
        const v = lines[i].split(',');
        pts.push([Number(v[0]) * 1000, v[col] === '' ? null : (Number(v[col]) + decl + 360) % 360]);
      }
      heading.push({ name: 'x-io Fusion (peer)', colour: '#2a9d55', points: pts });
    }
  }
  // Samples: the raw magnetometer, and the same calibrated.
  const m = trace.magnetometer;
  const step = Math.max(1, Math.floor(m.rows / 1500));
  const nS = Math.floor(m.rows / step);
  const raw = new Float64Array(nS * 3),
    cal = new Float64Array(nS * 3),
    v = new Float64Array(3);
  const used = calibration ?? e.calibration;
  for (let i = 0; i < nS; i++) {
    const o = i * step * 4;
    raw[3 * i] = m.values[o + 1];
    raw[3 * i + 1] = m.values[o + 2];
    raw[3 * i + 2] = m.values[o + 3];
    applyCalibration(v, [raw[3 * i], raw[3 * i + 1], raw[3 * i + 2]], used);
    cal[3 * i] = v[0];
    cal[3 * i + 1] = v[1];
    cal[3 * i + 2] = v[2];
  }
  const H = 1540;
  return `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif">
<style>.t{font-size:14px;font-weight:bold}.ax{font-size:10px}.frame{fill:none;stroke:#bbb}</style><rect width="100%" height="100%" fill="#fff"/>
<text x="${PAD}" y="24" class="t">${basename(file)} — ${trace.meta.device ?? ''} ${trace.meta.recordedAt}</text>
${lineChart(70, 260, 'Heading (°, true north when the position is known)', '°', heading, { yMin: 0, yMax: 360, wrap: true })}
${lineChart(400, 180, 'Field strength |B| after calibration', ' µT', [{ name: '|B|', colour: '#3d7dd8', points: field }])}
${lineChart(650, 180, 'Dip angle (field below the horizontal)', '°', [{ name: 'dip', colour: '#8a4fd8', points: dip }])}
${sphereViews(900, 'Magnetometer samples, raw', raw, nS, null)}
${sphereViews(1210, `Calibrated (${used.quality === 'none' ? 'no calibration' : `${used.solver}-parameter fit, |B| ${used.fieldStrengthUt.toFixed(1)} µT`})`, cal, nS, used.quality === 'none' ? null : used.fieldStrengthUt)}
</svg>
`;
}

export function cmdPlot(args: string[], out: StdoutWriter): void {
  const { values, positionals } = parseCliArgs(args, { out: 'string', calibration: 'string' });
  if (positionals.length !== 1) throw new BadInput('plot needs exactly one trace FILE');
  const svg = plotSvg(positionals[0], typeof values.calibration === 'string' ? values.calibration : undefined);
  if (typeof values.out === 'string') {
    try {
      writeFileSync(values.out, svg);
    } catch (e) {
      throw fileProblem(values.out, e, 'cannot write');
    }
    process.stderr.write(`compass: wrote ${values.out}\n`);
  } else {
    out.write(svg);
  }
}
