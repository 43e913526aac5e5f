/**
 * How the project scores a heading against the truth. Pure (no Node, no DOM), shared by the
 * `compass report`, the bench and the tests, so every figure in docs/results.md is computed one way.
 *
 * A missing heading is an infinite error, never 0°: it is never "within" any stated accuracy,
 * and it is counted apart (`missing`) so that an MAE over the headings given cannot hide it.
 */

/** Signed shortest arc a − b in (−180, 180]; non-finite input gives NaN (callers decide). */
export function signedErrorDeg(a: number, b: number): number {
  const d = ((((a - b) % 360) + 540) % 360) - 180;
  return d === -180 ? 180 : d;
}

/** |heading − truth| in [0, 180]; a missing heading is an infinite error. */
export function headingErrorDeg(headingDeg: number | null, truthDeg: number): number {
  if (headingDeg === null || !Number.isFinite(headingDeg)) return Infinity;
  return Math.abs(signedErrorDeg(headingDeg, truthDeg));
}

/** One scored instant: what was shown (or null), what was true, and what was claimed. */
export interface ScoredRow {
  tMs: number;
  headingDeg: number | null;
  truthDeg: number | null;
  accuracyDeg: number | null;
  disturbed: boolean;
}

export interface Score {
  /** Mean absolute error over the rows that had a heading, degrees (NaN when none had). */
  maeDeg: number;
  /** Rows scored (truth known, inside the window), with or without a heading. */
  n: number;
  /** Of those, rows without a heading. */
  missing: number;
  /** Share of scored rows whose error lay within the stated accuracy (missing ones never do). */
  coverage: number;
  /** The same among the rows that had a heading: how honest the figure is that the user was shown. */
  coverageShown: number;
  /** Median stated accuracy over rows that stated one, degrees (NaN when none). */
  medianStatedDeg: number;
  /** The error 68% of scored rows stay within (missing rows count as infinite), degrees. */
  errorP68Deg: number;
  /** Share of all rows (in or out of the window) flagged as disturbed. */
  flaggedShare: number;
}

function median(sorted: number[]): number {
  return sorted.length ? sorted[sorted.length >> 1] : NaN;
}

/**
 * Scores rows from `fromMs` on (the tyrex authors' window: first truth + 5 s). Rows must be in
 * time order; rows without truth are left out of everything but `flaggedShare`.
 */
export function scoreRows(rows: readonly ScoredRow[], fromMs: number): Score {
  let sum = 0,
    given = 0,
    n = 0,
    missing = 0,
    covered = 0,
    flagged = 0;
  const errs: number[] = [];
  const stated: number[] = [];
  for (const r of rows) {
    if (r.disturbed) flagged++;
    if (r.tMs < fromMs || r.truthDeg === null) continue;
    n++;
    const e = headingErrorDeg(r.headingDeg, r.truthDeg);
    errs.push(e);
    if (!Number.isFinite(e)) {
      missing++;
      continue;
    }
    sum += e;
    given++;
    if (r.accuracyDeg !== null && Number.isFinite(r.accuracyDeg)) {
      stated.push(r.accuracyDeg);
      if (e <= r.accuracyDeg) covered++;
    }
  }
  errs.sort((a, b) => a - b);
  stated.sort((a, b) => a - b);
  return {
    maeDeg: given ? sum / given : NaN,
    n,
    missing,
    coverage: n ? covered / n : NaN,
    coverageShown: given ? covered / given : NaN,
    medianStatedDeg: median(stated),
    errorP68Deg: errs.length ? errs[Math.floor(0.68 * (errs.length - 1))] : NaN,
    flaggedShare: rows.length ? flagged / rows.length : 0,
  };
}

/** The first time the truth knows a heading, ms, or NaN. */
export function firstTruthMs(heading: ReadonlyArray<readonly [number, number | null]>): number {
  for (const [t, h] of heading) if (h !== null) return t;
  return NaN;
}
