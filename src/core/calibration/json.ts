/**
 * The calibration as JSON, the shape `compass calibrate` writes (docs/command.md):
 * {"solver": "4|7|10", "offset": [x, y, z], "softIron": [[…],[…],[…]], "fieldStrength",
 *  "fitErrorPercent", "samplesUsed", "coverage"}. The reader checks every field and refuses
 * the rest with a message; it never repairs. The app's stored and exported calibrations use
 * the same shape plus `quality`, `savedAt` and `device`.
 */
import type { Fitted } from './calibrator';
import type { CalibrationQuality, MagCalibration } from './model';
import { InputError, quoted } from '../input-error';
import { softIronProblem } from './soft-iron-check';

export class CalibrationFileError extends InputError {}

/**
 * A calibration file is a few hundred bytes; one over 16 KB is not one, and is refused before it
 * is parsed (in the app, before it is even read).
 */
export const MAX_CALIBRATION_FILE_BYTES = 16_384;

const r = (v: number, d: number) => Math.round(v * 10 ** d) / 10 ** d;

export interface CalibrationJson {
  solver: '4' | '7' | '10';
  offset: [number, number, number];
  softIron: [[number, number, number], [number, number, number], [number, number, number]];
  fieldStrength: number;
  fitErrorPercent: number;
  samplesUsed: number;
  coverage: number;
  quality?: CalibrationQuality;
}

export function calibrationToJson(c: Fitted | MagCalibration): CalibrationJson {
  const w = c.softIron;
  return {
    solver: String(c.solver || 4) as CalibrationJson['solver'],
    offset: [r(c.offsetUt[0], 3), r(c.offsetUt[1], 3), r(c.offsetUt[2], 3)],
    softIron: [
      [r(w[0], 6), r(w[1], 6), r(w[2], 6)],
      [r(w[3], 6), r(w[4], 6), r(w[5], 6)],
      [r(w[6], 6), r(w[7], 6), r(w[8], 6)],
    ],
    fieldStrength: r(c.fieldStrengthUt, 3),
    fitErrorPercent: r(c.fitErrorPercent, 3),
    samplesUsed: c.samplesUsed,
    coverage: r(c.coverage, 3),
    quality: c.quality,
  };
}

const finite = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

/** Validates parsed JSON as a calibration; `where` names the file in messages. */
export function calibrationFromJson(v: unknown, where: string): MagCalibration {
  const fail = (msg: string): never => {
    throw new CalibrationFileError(`${where}: ${msg}`);
  };
  if (typeof v !== 'object' || v === null || Array.isArray(v)) fail('must be a JSON object with solver, offset, softIron, fieldStrength, fitErrorPercent');
  const o = v as Record<string, unknown>;
  const solver = Number(o.solver);
  if (solver !== 4 && solver !== 7 && solver !== 10) fail(`solver must be "4", "7" or "10", got ${quoted(o.solver)}`);
  const off = o.offset;
  if (!Array.isArray(off) || off.length !== 3 || !off.every(finite)) fail('offset must be a list of 3 numbers (µT)');
  if ((off as number[]).some((x) => Math.abs(x) > 5000)) fail('offset is implausibly large (over 5000 µT)');
  const w = o.softIron;
  if (!Array.isArray(w) || w.length !== 3 || !w.every((row) => Array.isArray(row) && row.length === 3 && row.every(finite)))
    fail('softIron must be a 3×3 list of numbers');
  const flat = (w as number[][]).flat();
  for (let i = 0; i < 3; i++) for (let j = i + 1; j < 3; j++) if (Math.abs(flat[i * 3 + j] - flat[j * 3 + i]) > 1e-6) fail('softIron must be symmetric');
  if (flat.some((x) => Math.abs(x) > 5)) fail("softIron entries must lie within ±5; a phone's correction is near the identity");
  const shape = softIronProblem(flat);
  if (shape) fail(shape);
  if (!finite(o.fieldStrength) || o.fieldStrength <= 0 || o.fieldStrength > 1000) fail('fieldStrength must be a positive number of µT');
  if (!finite(o.fitErrorPercent) || o.fitErrorPercent < 0 || o.fitErrorPercent > 100) fail('fitErrorPercent must be a number from 0 to 100');
  const samplesUsed = o.samplesUsed === undefined ? 0 : o.samplesUsed;
  if (!finite(samplesUsed) || samplesUsed < 0) fail('samplesUsed must be a non-negative number');
  const coverage = o.coverage === undefined ? 0 : o.coverage;
  if (!finite(coverage) || coverage < 0 || coverage > 1) fail('coverage must be a number from 0 to 1');
  const q = o.quality;
  if (q !== undefined && q !== 'provisional' && q !== 'good') fail('quality must be "provisional" or "good"');
  return {
    offsetUt: Float64Array.from(off as number[]),
    softIron: Float64Array.from(flat),
    fieldStrengthUt: o.fieldStrength as number,
    fitErrorPercent: o.fitErrorPercent as number,
    quality: (q as CalibrationQuality | undefined) ?? ((o.fitErrorPercent as number) <= 3.5 ? 'good' : 'provisional'),
    solver: solver as 4 | 7 | 10,
    samplesUsed: samplesUsed as number,
    coverage: coverage as number,
  };
}
