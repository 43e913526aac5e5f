/**
 * Background calibration: samples go into the diverse buffer as readings arrive; now and then
 * the best solver the buffer supports is run, the fit is judged against sane bounds, and it
 * replaces the calibration in use only if it is better on the same samples. Refusals carry
 * their reason, so `compass calibrate` and the guided screen can say why.
 */
import { type MagCalibration, type CalibrationQuality, copyCalibration } from './model';
import { SampleBuffer, type SampleBufferSettings } from './buffer';
import { type FitResult, type Solver, fit, fit4, fitOffset, shapeErrorPercent } from './fit';
import { jacobiEigen, scatter3 } from './linalg';

export interface CalibratorSettings {
  buffer: Partial<SampleBufferSettings>;
  /** Samples and coverage each solver needs (NXP v7 and MotionCal wait for 10-30× the unknowns). */
  minSamples: Record<Solver, number>;
  minCoverage: Record<Solver, number>;
  /** The samples' spread: smallest over largest eigenvalue of their covariance (Android's hub refuses above 15:1). */
  minSpreadRatio: number;
  /** Earth's field is 22-67 µT everywhere (NXP, MotionCal); a wider window admits distorted units. */
  fieldRangeUt: [number, number];
  /** With a position, the fitted strength may differ from the WMM's by this share (ArduPilot allows 30%). */
  expectedFieldShare: number;
  maxOffsetUt: number;
  maxFitErrorPercent: number;
  /** The soft-iron correction's eigenvalues must lie in this range (it has determinant 1). */
  softIronRange: [number, number];
  /** `good` below this fit error (NXP's "5 bars": 3.5%) with at least `goodCoverage`. */
  goodFitErrorPercent: number;
  goodCoverage: number;
  /** A first calibration's offset must be this many standard errors from none. */
  firstOffsetSigmas: number;
  /** Background solving: at most this often, and only after this many new samples. */
  solveEveryMs: number;
  minNewSamples: number;
  /** A calibration's claim on its coverage fades with this time constant, so a changed phone is relearned, ms. */
  ageTimeConstantMs: number;
  /**
   * An offset-only update is tried only when today's samples put the kept calibration's shape
   * error above this, percent, and must bring it down to `offsetOnlyShare` of it ...
   */
  offsetOnlyAboveErrorPercent: number;
  offsetOnlyShare: number;
  /** ... and move the offset by at most this much, µT (more is a new phone or case: a whole fit's job). */
  maxOffsetMoveUt: number;
}

export const defaultCalibratorSettings: Readonly<CalibratorSettings> = {
  buffer: {},
  minSamples: { 4: 30, 7: 80, 10: 120 },
  minCoverage: { 4: 0.25, 7: 0.4, 10: 0.5 },
  minSpreadRatio: 1 / 15,
  fieldRangeUt: [15, 100],
  expectedFieldShare: 0.3,
  maxOffsetUt: 1500,
  maxFitErrorPercent: 6,
  softIronRange: [0.6, 1.6],
  goodFitErrorPercent: 3.5,
  goodCoverage: 0.5,
  firstOffsetSigmas: 4,
  solveEveryMs: 2000,
  minNewSamples: 10,
  ageTimeConstantMs: 24 * 3600 * 1000,
  offsetOnlyAboveErrorPercent: 5,
  offsetOnlyShare: 0.7,
  maxOffsetMoveUt: 20,
};

export type Refusal =
  { reason: 'too-few-samples'; message: string } | { reason: 'not-diverse'; message: string } | { reason: 'out-of-bounds'; message: string };

export interface Fitted extends FitResult {
  samplesUsed: number;
  coverage: number;
  quality: CalibrationQuality;
}

export function toCalibration(f: Fitted): MagCalibration {
  return copyCalibration(f);
}

const cov = new Float64Array(9),
  covMean = new Float64Array(3),
  covVal = new Float64Array(3),
  covVec = new Float64Array(9);

/** Smallest over largest eigenvalue of the samples' covariance: ~1 for a sphere, ~0 for a plane or a line. */
export function spreadRatio(samples: Float64Array, n: number): number {
  scatter3(cov, covMean, samples, n);
  jacobiEigen(cov, 3, covVal, covVec);
  const lo = Math.min(covVal[0], covVal[1], covVal[2]),
    hi = Math.max(covVal[0], covVal[1], covVal[2]);
  return hi > 0 ? Math.max(0, lo) / hi : 0;
}

export class Calibrator {
  readonly settings: CalibratorSettings;
  readonly buffer: SampleBuffer;
  /** The fit in use, if any. */
  current: Fitted | null = null;
  private currentAtMs = 0;
  /** Bumped whenever `current` changes. */
  version = 0;
  lastRefusal: Refusal | null = null;
  private readonly scratch: Float64Array;
  private lastSolveMs = -Infinity;
  private sizeAtLastSolve = 0;
  private keptSinceSolve = 0;

  constructor(settings: Partial<CalibratorSettings> = {}) {
    this.settings = { ...defaultCalibratorSettings, ...settings };
    this.buffer = new SampleBuffer(this.settings.buffer);
    this.scratch = new Float64Array(this.buffer.capacity * 3);
  }

  /** Starts from a calibration found earlier (stored, or given to `replay --calibration`). */
  adopt(cal: MagCalibration, atMs: number): void {
    this.current = { ...copyCalibration(cal), solver: (cal.solver || 4) as Solver, softIronMin: 1, softIronMax: 1 };
    this.currentAtMs = atMs;
    this.buffer.setCentre(cal.offsetUt[0], cal.offsetUt[1], cal.offsetUt[2]);
  }

  /** Forgets the fit and the samples. */
  reset(): void {
    this.current = null;
    this.buffer.clear();
    this.keptSinceSolve = 0;
    this.lastRefusal = null;
    this.version++;
  }

  /** Offers a raw reading and the gravity estimate; true when it became a sample. */
  add(tMs: number, x: number, y: number, z: number, gx: number, gy: number, gz: number): boolean {
    const b = this.buffer;
    const kept = b.add(tMs, x, y, z, gx, gy, gz);
    if (!kept) return false;
    this.keptSinceSolve++;
    // The first offset estimate, for binning only: a sphere fit on what has arrived so far.
    if (!b.centred && b.size >= this.settings.minSamples[4] && b.size % 10 === 0) {
      const n = b.copySamples(this.scratch);
      if (spreadRatio(this.scratch, n) >= this.settings.minSpreadRatio) {
        const f = fit4(this.scratch, n);
        if (f && f.fieldStrengthUt > 5 && f.fieldStrengthUt < 200) b.setCentre(f.offsetUt[0], f.offsetUt[1], f.offsetUt[2]);
      }
    }
    return true;
  }

  /** Whether a background solve is due. */
  due(tMs: number): boolean {
    return this.keptSinceSolve >= this.settings.minNewSamples && tMs - this.lastSolveMs >= this.settings.solveEveryMs;
  }

  /**
   * Fits the buffer with the best solver it supports (falling back to simpler ones) and
   * judges the result. `expectedFieldUt` is the WMM's strength at the position, or null.
   */
  solve(expectedFieldUt: number | null): Fitted | Refusal {
    const n = this.buffer.copySamples(this.scratch);
    const coverage = this.buffer.coverage();
    const s = this.settings;
    if (n < s.minSamples[4]) {
      return {
        reason: 'too-few-samples',
        message: `too few samples: ${n} from different orientations, at least ${s.minSamples[4]} are needed. Turn the phone through many orientations.`,
      };
    }
    const spread = spreadRatio(this.scratch, n);
    if (spread < s.minSpreadRatio || coverage < s.minCoverage[4]) {
      return {
        reason: 'not-diverse',
        message: `the samples are not diverse enough (they cover ${Math.round(coverage * 100)}% of the orientations and lie ${spread < s.minSpreadRatio ? 'near a plane' : 'in a few directions'}): for instance the phone only turned while lying flat. Tip it forwards, backwards, onto each side and face down.`,
      };
    }
    let last: Refusal | null = null;
    for (const solver of [10, 7, 4] as const) {
      if (n < s.minSamples[solver] || coverage < s.minCoverage[solver]) continue;
      const f = this.robustFit(solver, n);
      const why = f ? this.outOfBounds(f, expectedFieldUt) : 'the fit did not converge to an ellipsoid';
      if (f && !why) {
        const quality: CalibrationQuality = f.fitErrorPercent <= s.goodFitErrorPercent && coverage >= s.goodCoverage ? 'good' : 'provisional';
        return { ...f, samplesUsed: n, coverage, quality };
      }
      last = { reason: 'out-of-bounds', message: `the ${solver}-parameter fit was refused: ${why}` };
    }
    return last ?? { reason: 'not-diverse', message: 'the samples support no solver' };
  }

  /**
   * Fits, then drops the samples far off the fitted surface (a magnet passing by, a reading
   * from before the phone's case changed) and fits again, if they are few. Returns the fit on
   * the kept samples; `this.scratch` then holds them first.
   */
  private robustFit(solver: Solver, n: number): FitResult | null {
    const f = fit(solver, this.scratch, n);
    if (!f) return f;
    const w = f.softIron,
      v = f.offsetUt,
      b = f.fieldStrengthUt;
    const limitUt = Math.max(4 * (f.fitErrorPercent / 100) * b, 0.01 * b);
    let kept = 0;
    for (let i = 0; i < n; i++) {
      const x = this.scratch[3 * i] - v[0],
        y = this.scratch[3 * i + 1] - v[1],
        z = this.scratch[3 * i + 2] - v[2];
      const r = Math.hypot(w[0] * x + w[1] * y + w[2] * z, w[3] * x + w[4] * y + w[5] * z, w[6] * x + w[7] * y + w[8] * z) - b;
      if (Math.abs(r) <= limitUt) {
        this.scratch[3 * kept] = this.scratch[3 * i];
        this.scratch[3 * kept + 1] = this.scratch[3 * i + 1];
        this.scratch[3 * kept + 2] = this.scratch[3 * i + 2];
        kept++;
      }
    }
    if (kept === n || kept < 0.9 * n || kept < this.settings.minSamples[solver]) {
      this.buffer.copySamples(this.scratch);
      return f;
    }
    const again = fit(solver, this.scratch, kept);
    this.buffer.copySamples(this.scratch);
    return again && again.fitErrorPercent < f.fitErrorPercent ? again : f;
  }

  private outOfBounds(f: FitResult, expectedFieldUt: number | null): string | null {
    const s = this.settings;
    const b = f.fieldStrengthUt;
    if (b < s.fieldRangeUt[0] || b > s.fieldRangeUt[1]) return `field strength ${b.toFixed(1)} µT is outside ${s.fieldRangeUt[0]}-${s.fieldRangeUt[1]} µT`;
    if (expectedFieldUt !== null && Math.abs(b - expectedFieldUt) > s.expectedFieldShare * expectedFieldUt) {
      return `field strength ${b.toFixed(1)} µT is too far from the ${expectedFieldUt.toFixed(1)} µT expected here`;
    }
    const off = Math.hypot(f.offsetUt[0], f.offsetUt[1], f.offsetUt[2]);
    if (off > s.maxOffsetUt) return `offset ${off.toFixed(0)} µT is larger than ${s.maxOffsetUt} µT`;
    if (f.fitErrorPercent > s.maxFitErrorPercent)
      return `fit error ${f.fitErrorPercent.toFixed(1)}% is above ${s.maxFitErrorPercent}% (a disturbed field, or too little data)`;
    if (f.softIronMin < s.softIronRange[0] || f.softIronMax > s.softIronRange[1])
      return `soft iron ${f.softIronMin.toFixed(2)}-${f.softIronMax.toFixed(2)} is outside ${s.softIronRange[0]}-${s.softIronRange[1]}`;
    return null;
  }

  /**
   * A background step: when due, solves, and adopts the result if it is better than the
   * calibration in use on the same samples. Returns whether the calibration changed.
   */
  step(tMs: number, expectedFieldUt: number | null): boolean {
    if (!this.due(tMs)) return false;
    this.lastSolveMs = tMs;
    this.keptSinceSolve = 0;
    const r = this.solve(expectedFieldUt);
    if ('reason' in r) {
      this.lastRefusal = r;
      // Too little of the sphere for a whole fit may still show that the offset has moved.
      return this.offsetOnly(tMs, expectedFieldUt);
    }
    this.lastRefusal = null;
    // Until there is a fit, bin around the best estimate so far so coverage means something.
    this.buffer.setCentre(r.offsetUt[0], r.offsetUt[1], r.offsetUt[2]);
    if (!this.better(r, tMs)) return this.offsetOnly(tMs, expectedFieldUt);
    this.current = r;
    this.currentAtMs = tMs;
    this.version++;
    return true;
  }

  /**
   * The calibration in use, its soft iron kept and its offset fitted afresh to today's samples
   * (a hard iron moves between days: a case, a magnet in a cover), adopted if it fits them
   * clearly better. From samples near a plane only the offset's part in that plane is refitted.
   */
  private offsetOnly(tMs: number, expectedFieldUt: number | null): boolean {
    const cur = this.current,
      s = this.settings;
    if (!cur) return false;
    const n = this.buffer.copySamples(this.scratch);
    if (n < s.minSamples[4]) return false;
    const f = fitOffset(this.scratch, n, cur.softIron, cur.offsetUt, s.minSpreadRatio);
    if (!f || this.outOfBounds(f, expectedFieldUt)) return false;
    // (outOfBounds refits nothing: it only checks the candidate's numbers.)
    const moved = Math.hypot(f.offsetUt[0] - cur.offsetUt[0], f.offsetUt[1] - cur.offsetUt[1], f.offsetUt[2] - cur.offsetUt[2]);
    if (moved > s.maxOffsetMoveUt) return false;
    // Only a calibration that today's samples say is no longer good is touched: walking about a
    // building, the field's own variation from place to place looks like an offset of a few µT.
    const curError = shapeErrorPercent(this.scratch, n, cur.offsetUt, cur.softIron);
    if (curError <= s.offsetOnlyAboveErrorPercent || !(f.fitErrorPercent <= s.offsetOnlyShare * curError)) return false;
    const coverage = this.buffer.coverage();
    this.current = {
      ...f,
      samplesUsed: n,
      coverage: Math.max(cur.coverage, coverage),
      solver: cur.solver,
      quality: f.fitErrorPercent <= s.goodFitErrorPercent && cur.quality === 'good' ? 'good' : 'provisional',
    };
    this.currentAtMs = tMs;
    this.version++;
    return true;
  }

  /**
   * A first calibration must find an offset the samples can tell from none: a magnetometer the
   * operating system already calibrates (Chrome's) has almost none, and a fit from a few dozen
   * noisy samples would otherwise put one there (half a µT from the truth: 1.5° of heading where
   * the horizontal field is 17 µT). The offset's standard error is about the fit's residual over
   * √(n/3), widened by the share of the sphere the samples leave out.
   */
  private significant(candidate: Fitted): boolean {
    const v = candidate.offsetUt;
    const residualUt = (candidate.fitErrorPercent / 100) * candidate.fieldStrengthUt;
    const seUt = residualUt / Math.sqrt(Math.max(1, candidate.samplesUsed) / 3) / Math.sqrt(Math.max(0.05, candidate.coverage));
    return Math.hypot(v[0], v[1], v[2]) > this.settings.firstOffsetSigmas * seUt;
  }

  private better(candidate: Fitted, tMs: number): boolean {
    const cur = this.current;
    if (!cur) return this.significant(candidate);
    const n = this.buffer.copySamples(this.scratch);
    // The kept calibration is judged by its shape on today's samples, its strength refitted to
    // them: the strength belongs to the place, not the phone.
    const curError = shapeErrorPercent(this.scratch, n, cur.offsetUt, cur.softIron);
    // Today's samples say the old calibration is wrong (a new case, a magnet): replace it.
    if (curError > this.settings.maxFitErrorPercent) return true;
    // Otherwise the new one must fit today's samples clearly better and cover about as much of
    // the sphere as the old one did; the old one's coverage counts for less as it ages.
    const agedCoverage = cur.coverage * Math.exp(-(tMs - this.currentAtMs) / this.settings.ageTimeConstantMs);
    const clearlyBetter = candidate.fitErrorPercent <= 0.97 * curError && candidate.coverage >= agedCoverage - 0.05;
    // Or it fits as well from clearly more of the sphere: the same answer, better founded. A quiet
    // magnetometer's first fit from a third of the sphere can already be exact, and without this
    // it would stay "provisional" however far the phone is then turned.
    const betterFounded = candidate.fitErrorPercent <= 1.03 * curError && candidate.coverage >= agedCoverage + 0.1;
    return clearlyBetter || betterFounded;
  }
}
