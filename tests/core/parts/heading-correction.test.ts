import { describe, expect, it } from 'vitest';
import { headingInnovation } from '../../../src/core/attitude';
import { applyHeading, rewindAtOnset, startAttitude, useGyroAttitude } from '../../../src/core/parts/heading-correction';
import type { EngineParts } from '../../../src/core/parts/parts';
import { fusedHeading } from '../../../src/core/parts/reference-heading';
import { snapshotAttitude } from '../../../src/core/rewind';
import { type V3, attitude, headingError, readings, worldField } from '../../../src/sim/scenario';
import { feedGyro, partsWith } from '../../helpers/engine-parts';

const EARTH = worldField(0, 60, 50);
const TRUE_DEG = 100;
/** The still phone's readings: flat, its top at magnetic 100°. */
const still = readings(attitude(TRUE_DEG, 0, 0), EARTH);
/** The field the phone would read at heading h (a field bent by 100° − h, as far as its heading goes). */
const fieldAt = (headingDeg: number): V3 => readings(attitude(headingDeg, 0, 0), EARTH).mag;
const SIGMA_RAD = (2 * Math.PI) / 180;

/** The attitude's heading of the screen's top, degrees (null: none). */
function heading(p: EngineParts, tMs: number): number | null {
  return fusedHeading(p, tMs) ? p.state.magneticHeadingDeg : null;
}

/** One heading measurement of field `m` as the paths take it (trusted; `realign` as the judge says), then the snapshot they keep. */
function measure(p: EngineParts, tMs: number, m: V3, realign = false): void {
  feedGyro(p, tMs, [0, 0, 0]);
  if (headingInnovation(p.attitude, m[0], m[1], m[2], p.innovation)) applyHeading(p, tMs, p.innovation, SIGMA_RAD, realign, false);
  snapshotAttitude(p.rewind, p.attitude, tMs);
}

/** The attitude started from `startHeadingDeg`'s field, gravity up; the gyroscope reading zero (still). */
function started(startHeadingDeg: number): EngineParts {
  const p = partsWith();
  const m = fieldAt(startHeadingDeg),
    a = still.acc;
  expect(startAttitude(p, 0, a[0], a[1], a[2], m[0], m[1], m[2])).toBe(true);
  return p;
}

describe('heading correction: putting the fused heading right', () => {
  it('an attitude started from a pose has the heading of that pose, and is not yet confirmed', () => {
    const p = started(TRUE_DEG);
    expect(headingError(heading(p, 0), TRUE_DEG)).toBeLessThan(1e-6);
    expect(p.correction.confirmed).toBe(false);
    // Confirmed, then started again (after a gap): what confirmed the old attitude says nothing of the new one.
    measure(p, 100, still.mag);
    expect(p.correction.confirmed).toBe(true);
    const a = still.acc,
      m = still.mag;
    startAttitude(p, 5000, a[0], a[1], a[2], m[0], m[1], m[2]);
    expect(p.correction.confirmed).toBe(false);
    // Up and north parallel (the field along gravity) start nothing.
    const q = partsWith();
    expect(startAttitude(q, 0, 0, 0, 9.8, 0, 0, -50)).toBe(false);
    expect(q.attitude.ready).toBe(false);
  });

  it('a heading started 40° wrong is set whole by the first trusted measurement, which confirms it', () => {
    const p = started(TRUE_DEG - 40); // started from a bent field
    measure(p, 100, still.mag);
    expect(headingError(heading(p, 100), TRUE_DEG)).toBeLessThan(1); // within half the measurement's own 2°
    expect(p.correction.confirmed).toBe(true);
    expect(p.correction.realignedTMs).toBe(100);
  });

  it('a confirmed heading found 40° wrong is realigned whole; a measurement not judged a realignment moves it only part way', () => {
    for (const realign of [true, false]) {
      const p = started(TRUE_DEG - 40);
      // The bent field was taken for the Earth's for 5 s: the heading is confident, and wrong.
      for (let t = 0; t <= 5000; t += 100) measure(p, t, fieldAt(TRUE_DEG - 40));
      expect(headingError(heading(p, 5000), TRUE_DEG - 40)).toBeLessThan(0.5);
      measure(p, 5100, still.mag, realign);
      const errDeg = headingError(heading(p, 5100), TRUE_DEG);
      if (realign) {
        expect(errDeg).toBeLessThan(1);
        expect(p.correction.realignedTMs).toBe(5100);
      } else {
        expect(errDeg).toBeGreaterThan(5);
        expect(p.correction.realignedTMs).toBeLessThan(5100);
      }
    }
  });

  it("a rewind at a disturbance's onset goes back rewindS, no further: the heading of then, without what the field did since", () => {
    const p = partsWith({ heading: { rewindS: 2 } });
    const a = still.acc,
      m0 = still.mag;
    startAttitude(p, 0, a[0], a[1], a[2], m0[0], m0[1], m0[2]);
    measure(p, 0, still.mag);
    const history = new Map<number, number>();
    // From 1 s on a magnet creeps in: the field says 130°, and the heading is pulled towards it.
    for (let t = 100; t <= 6000; t += 100) {
      measure(p, t, t < 1000 ? still.mag : fieldAt(TRUE_DEG + 30));
      history.set(t, heading(p, t)!);
    }
    expect(heading(p, 6000)! - TRUE_DEG).toBeGreaterThan(10); // pulled far
    expect(rewindAtOnset(p, 6000, false)).toBe(false); // no onset, no rewind
    expect(rewindAtOnset(p, 6000, true)).toBe(true);
    expect(p.state.diagnostics.rewinds).toBe(1);
    const after = heading(p, 6000)!;
    // Back to a snapshot at most 2 s (and one snapshot interval) before, with the still gyroscope since.
    expect(after).toBeLessThanOrEqual(history.get(4000)! + 1e-6);
    expect(after).toBeGreaterThanOrEqual(history.get(3700)! - 1e-6);
    expect(history.get(3700)! - TRUE_DEG).toBeGreaterThan(5); // (further back would have been visibly better)
  });

  // A bug (reported to the lead): the rewind goes to the latest snapshot at or before the
  // realignment, and snapshots are kept only every 0.25 s, so unless the realigning reading was
  // itself snapshotted the rewind restores the attitude from just before the realignment: the
  // wrong heading the realignment had put right. Here the realignment comes at 5.0 s, the snapshots
  // (10 Hz readings, one every 0.3 s) at 4.8 s and 5.1 s; the onset at 5.5 s rewinds to 4.8 s.
  it.fails('a rewind never goes back past a realignment: the heading it set stays', () => {
    const p = started(TRUE_DEG - 40);
    for (let t = 0; t <= 4900; t += 100) measure(p, t, fieldAt(TRUE_DEG - 40));
    measure(p, 5000, still.mag, true); // realigned: 100°
    expect(headingError(heading(p, 5000), TRUE_DEG)).toBeLessThan(1);
    for (let t = 5100; t <= 5500; t += 100) measure(p, t, fieldAt(TRUE_DEG + 10)); // a magnet comes
    expect(rewindAtOnset(p, 5500, true)).toBe(true);
    expect(headingError(heading(p, 5500), TRUE_DEG)).toBeLessThan(1);
  });

  it("the gyroscope-fused attitude serves a source only while the gyroscope reads; another source's attitude is dropped", () => {
    const p = started(TRUE_DEG);
    expect(useGyroAttitude(p, 0, 'magnetometer')).toBe(false); // no gyroscope reading yet
    expect(p.attitude.ready).toBe(false); // a fused attitude without a gyroscope is not kept
    const q = started(TRUE_DEG);
    feedGyro(q, 1000, [0, 0, 0]);
    expect(useGyroAttitude(q, 1100, 'magnetometer')).toBe(true);
    expect(q.clocks.measurementTMs).toBe(1100);
    expect(q.attitude.ready).toBe(true);
    // The platform's attitude is another source's: the magnetometer's is dropped, to start afresh.
    expect(useGyroAttitude(q, 1150, 'absolute-orientation')).toBe(true);
    expect(q.attitude.ready).toBe(false);
    expect(q.correction.attitudeSource).toBe('absolute-orientation');
    // The gyroscope stops: 300 ms later it no longer serves.
    expect(useGyroAttitude(q, 1300, 'absolute-orientation')).toBe(false);
    // Turned off in the settings (`--no-gyro`), it never does.
    const r = partsWith({ gyroFusion: false });
    feedGyro(r, 1000, [0, 0, 0]);
    expect(useGyroAttitude(r, 1010, 'magnetometer')).toBe(false);
  });
});
