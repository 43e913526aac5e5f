/**
 * The tyrex walks as a benchmark (tests/traces/tyrex/walks.json describes all 31; the walks
 * themselves are in the shared folder beside the repository, and a representative subset is
 * copied into tests/traces/tyrex/; docs/testing.md says which and where from). Each walk is scored the same way on every path: replayed with the
 * calibration run of its day, on the truth's axis, from the first truth + 5 s.
 *
 * Pure: the host loads the traces (Node in the command, the bench and the tests).
 */
import {
  type MagCalibration,
  CompassEngine,
  type EngineSettings,
  type MagneticModel,
  replayTrace,
  type SensorRates,
  type Trace,
  traceAtRates,
  truthAt,
} from '../core';
import { plainCompassRows } from './plain-compass';
import { type Score, type ScoredRow, firstTruthMs, scoreRows } from './score';

export type Motion = 'Texting' | 'AR' | 'RunningHand';

export interface WalkEntry {
  walk: string;
  phone: string;
  user: string;
  motion: Motion;
  disturbed: boolean;
  axis: 'screen-up' | 'camera';
  calibration: string;
  phoneOwnMaeDeg: number;
  bestPublishedMaeDeg: number;
  bestPublishedFilter: string;
  /** The walk and its calibration run are in tests/traces/tyrex/ too. */
  inTests: boolean;
}

/** The category a walk's targets are set for (issue #11): clean texting, clean AR, running, disturbed texting, disturbed AR. */
export type Category = 'clean texting' | 'clean AR' | 'running' | 'disturbed texting' | 'disturbed AR';

export function categoryOf(w: WalkEntry): Category {
  if (w.motion === 'RunningHand') return 'running';
  return `${w.disturbed ? 'disturbed' : 'clean'} ${w.motion === 'Texting' ? 'texting' : 'AR'}` as Category;
}

/** The fused MAE each category must meet (issue #11's targets). */
export const TARGET_MAE_DEG: Readonly<Record<Category, number>> = {
  'clean texting': 3.5,
  'clean AR': 5,
  running: 10,
  'disturbed texting': 15,
  'disturbed AR': 15,
};

export interface WalkScores {
  entry: WalkEntry;
  fused: Score;
  noGyro: Score;
  plain: Score;
  /** The default paths, from the trace's `orientation` stream (null without one): the platform alone, and with the gyroscope fused. */
  platformAlone: Score | null;
  platformFused: Score | null;
}

/** The rows a replay gives, for scoring: one per magnetometer reading. */
export function engineRows(
  trace: Trace,
  calibration: MagCalibration | null,
  settings: Partial<EngineSettings>,
  model: MagneticModel,
  noGyro: boolean,
  source: 'raw' | 'orientation' = 'raw',
): ScoredRow[] {
  const e = new CompassEngine(settings, model);
  if (calibration) e.setCalibration(calibration);
  const rows: ScoredRow[] = [];
  const cursor = { i: 0 };
  replayTrace(
    trace,
    e,
    (s) => {
      rows.push({
        tMs: s.tMs,
        headingDeg: s.headingDeg,
        truthDeg: trace.truth ? truthAt(trace.truth, s.tMs, cursor) : null,
        accuracyDeg: s.accuracyDeg,
        disturbed: s.disturbed,
      });
    },
    { noGyro, source },
  );
  return rows;
}

/**
 * Scores one walk on the fused path, without the gyroscope, and the plain compass; at `rates:
 * 'browser'` every path (the plain compass too) on the readings Chrome would have delivered.
 */
export function scoreWalk(
  entry: WalkEntry,
  recorded: Trace,
  calibration: MagCalibration | null,
  model: MagneticModel,
  settings: Partial<EngineSettings> = {},
  rates: SensorRates = 'native',
): WalkScores {
  if (!recorded.truth || !recorded.location) throw new Error(`${entry.walk}: a walk needs a truth and a location`);
  const trace = traceAtRates(recorded, rates);
  const fromMs = firstTruthMs(recorded.truth.heading) + 5000;
  const s = { axisMode: entry.axis, ...settings };
  const fused = scoreRows(engineRows(trace, calibration, s, model, false), fromMs);
  const noGyro = scoreRows(engineRows(trace, calibration, s, model, true), fromMs);
  const platformAlone = trace.orientation ? scoreRows(engineRows(trace, null, s, model, true, 'orientation'), fromMs) : null;
  const platformFused = trace.orientation && trace.gyroscope ? scoreRows(engineRows(trace, null, s, model, false, 'orientation'), fromMs) : null;
  const decl = model.fieldAt(recorded.location.lat, recorded.location.lon, recorded.location.altKm, recorded.recordedAtMs).declinationDeg;
  const cursor = { i: 0 };
  const truth = recorded.truth;
  const plain = scoreRows(
    plainCompassRows(trace, calibration, entry.axis, decl).map((r) => ({
      tMs: r.tMs,
      headingDeg: r.headingDeg,
      truthDeg: truthAt(truth, r.tMs, cursor),
      accuracyDeg: null,
      disturbed: false,
    })),
    fromMs,
  );
  return { entry, fused, noGyro, plain, platformAlone, platformFused };
}

/** The share of scored readings that had a heading. */
export function shownShare(s: Score): number {
  return s.n ? 1 - s.missing / s.n : NaN;
}

/**
 * Whether a walk meets issue #11's targets: fused ≤ plain and ≤ its category's limit; without a
 * gyroscope ≤ plain + 1°, with a heading shown at least half the time (issue #23).
 */
export function meetsTargets(w: WalkScores): { fused: boolean; noGyro: boolean; coverage: boolean } {
  const limit = TARGET_MAE_DEG[categoryOf(w.entry)];
  const honest = (s: Score) => s.coverage >= 0.68 && s.medianStatedDeg <= 2 * s.errorP68Deg;
  return {
    fused: w.fused.maeDeg <= Math.min(limit, w.plain.maeDeg),
    noGyro: w.noGyro.maeDeg <= w.plain.maeDeg + 1 && shownShare(w.noGyro) >= 0.5,
    coverage: honest(w.fused) && honest(w.noGyro),
  };
}

/** The median of a list (NaN for none). */
export function median(xs: number[]): number {
  const s = xs.filter(Number.isFinite).sort((a, b) => a - b);
  return s.length ? s[s.length >> 1] : NaN;
}
