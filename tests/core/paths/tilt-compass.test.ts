import { describe, expect, it } from 'vitest';
import type { EngineParts } from '../../../src/core/parts/parts';
import { defaultTiltCompassSettings, tiltCompassHeading } from '../../../src/core/paths/tilt-compass';
import { type M3, type V3, attitude, headingError, readings, referenceDevice, toDevice, trueHeadingOf, worldField } from '../../../src/sim/scenario';
import { calibratedField, feedAccel, partsWith } from '../../helpers/engine-parts';

/** No declination; a 60° dip, 50 µT (horizontal 25 µT). */
const EARTH = worldField(0, 60, 50);
const NONE: V3 = [0, 0, 0];

/** The heading of the screen's top where the field `bent` (world frame) says north is, for a phone in attitude `r`. */
function bentHeadingDeg(r: M3, bent: V3): number {
  const { mag, acc } = readings(r, bent);
  // The tilt compass's physics, done independently: east = m × up, north = up × east, heading of the top edge.
  const up = acc.map((v) => v / Math.hypot(...acc)) as V3;
  const e: V3 = [mag[1] * up[2] - mag[2] * up[1], mag[2] * up[0] - mag[0] * up[2], mag[0] * up[1] - mag[1] * up[0]];
  const n: V3 = [up[1] * e[2] - up[2] * e[1], up[2] * e[0] - up[0] * e[2], up[0] * e[1] - up[1] * e[0]];
  return ((Math.atan2(e[1], n[1]) * 180) / Math.PI + 360) % 360;
}

/** A phone without a gyroscope: the accelerometer at 50 Hz, the field at 10 Hz plus `magnetUt(tS)` (world), through the tilt compass. */
function run(
  p: EngineParts,
  rAt: (tS: number) => M3,
  fromMs: number,
  toMs: number,
  magnetUt: (tS: number) => V3,
  check: (tMs: number, ok: boolean, truthDeg: number, r: M3, bent: V3) => void,
): void {
  for (let t = fromMs; t <= toMs; t += 20) {
    const tS = t / 1000,
      r = rAt(tS);
    feedAccel(p, t, readings(r, EARTH).acc);
    if (t % 100 !== 0) continue;
    const d = magnetUt(tS);
    const bent: V3 = [EARTH[0] + d[0], EARTH[1] + d[1], EARTH[2] + d[2]];
    const ok = tiltCompassHeading(p, t, calibratedField(p, t, toDevice(r, bent)));
    check(t, ok, trueHeadingOf(r, referenceDevice('screen-up', 0))!, r, bent);
  }
}

describe('tilt compass: the field without a gyroscope', () => {
  it('the heading of a phone turning slowly while tipped follows the truth within a quarter second of the turn (5°)', () => {
    const p = partsWith({ gyroFusion: false });
    const rAt = (tS: number) => attitude(300 + 20 * tS, 15 + 10 * Math.sin(0.7 * tS), -10);
    let worst = 0,
      n = 0;
    run(
      p,
      rAt,
      0,
      6000,
      () => NONE,
      (t, ok, truthDeg) => {
        if (t < 1000) return;
        n++;
        worst = Math.max(worst, headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg));
      },
    );
    expect(n).toBeGreaterThan(45);
    expect(worst).toBeLessThan(5);
    expect(p.state.fused).toBe(false);
    expect(p.state.accuracyDeg).toBeGreaterThan(0);
  });

  it('a magnet: the clean heading is held (flagged) for maxHoldS, then the bent field is followed, flagged, with a ± that covers its error', () => {
    const p = partsWith({ gyroFusion: false });
    const r = attitude(150, 0, 0);
    const truth = trueHeadingOf(r, referenceDevice('screen-up', 0))!;
    // A magnet 20 µT strong from the east and above, from 4 s on.
    const magnet = (tS: number): V3 => (tS < 4 ? NONE : [16, 4, 11]);
    const holdS = defaultTiltCompassSettings.maxHoldS;
    let heldRight = 0,
      held = 0,
      followed = 0,
      covered = 0;
    run(
      p,
      () => r,
      0,
      4000 + (holdS + 2) * 1000,
      magnet,
      (t, ok, truthDeg, rNow, bent) => {
        if (t < 4100) return;
        expect(p.state.disturbed).toBe(true);
        if (t < 4000 + holdS * 1000 - 100) {
          held++;
          if (headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg) < 0.5) heldRight++;
        } else if (t > 4000 + holdS * 1000 + 500) {
          followed++;
          const bentDeg = bentHeadingDeg(rNow, bent);
          expect(headingError(bentDeg, truth)).toBeGreaterThan(20); // the magnet's bend is large
          expect(headingError(ok ? p.state.magneticHeadingDeg : null, bentDeg)).toBeLessThan(1);
          if (p.state.accuracyDeg !== null && p.state.accuracyDeg >= headingError(p.state.magneticHeadingDeg, truth)) covered++;
        }
      },
    );
    expect(held).toBeGreaterThan(20);
    expect(heldRight).toBe(held);
    expect(followed).toBeGreaterThan(10);
    expect(covered).toBe(followed);
  });

  // A finding (reported to the lead): without a gyroscope the gates are wide by design (a false
  // alarm freezes the needle), and a magnet placed 20 µT east of a still phone (strength +7.7 %,
  // dip −6.4°, a jump of 3.9 µT) passes them all, turning the heading by 38.7°. The field is then
  // followed unflagged, while the stated ± is 9° and shrinks to 6° within 5 s (the local field
  // learns the magnet's): the needle is 39° off and says it is good to 6°.
  it.fails("a magnet that turns a still phone's heading by 39° is flagged, or the stated ± covers the error", () => {
    const p = partsWith({ gyroFusion: false });
    const r = attitude(0, 0, 0);
    const magnet = (tS: number): V3 => (tS < 4 ? NONE : [20, 0, 0]);
    run(
      p,
      () => r,
      0,
      9000,
      magnet,
      (t, ok, truthDeg) => {
        if (t < 5000) return;
        const errDeg = headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg);
        expect(errDeg).toBeGreaterThan(35); // the bend is followed
        expect(p.state.disturbed || (p.state.accuracyDeg ?? 0) >= errDeg).toBe(true);
      },
    );
  });

  it('a field bent further than maxFollowBendDeg from the local one is not followed: no heading, disturbed-field', () => {
    const p = partsWith({ gyroFusion: false, tiltCompass: { maxHoldS: 0.5 } });
    const r = attitude(10, 0, 0);
    // A strong magnet: 40 µT more of horizontal field the other way, and 30 µT up.
    const magnet = (tS: number): V3 => (tS < 3 ? NONE : [0, -40, 30]);
    let after = 0;
    run(
      p,
      () => r,
      0,
      5000,
      magnet,
      (t, ok) => {
        if (t < 4000) return;
        after++;
        expect(ok).toBe(false);
        expect(p.state.magneticHeadingDeg).toBeNull();
        expect(p.state.noHeadingReason).toBe('disturbed-field');
      },
    );
    expect(after).toBeGreaterThan(8);
  });

  it("a phone started inside a magnet's field has no heading to hold or follow: none until a clean field", () => {
    const p = partsWith({ gyroFusion: false });
    const r = attitude(77, 0, 0);
    const magnet = (tS: number): V3 => (tS < 5 ? [50, 30, -40] : NONE);
    let shown = 0,
      rightAfter = 0;
    run(
      p,
      () => r,
      0,
      7000,
      magnet,
      (t, ok, truthDeg) => {
        if (t < 5000 && ok) shown++;
        if (t > 6000 && headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg) < 1) rightAfter++;
      },
    );
    expect(shown).toBe(0);
    expect(rightAfter).toBeGreaterThan(8);
  });
});
