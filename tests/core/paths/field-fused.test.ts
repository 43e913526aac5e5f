import { describe, expect, it } from 'vitest';
import type { EngineParts } from '../../../src/core/parts/parts';
import { fieldFusedHeading } from '../../../src/core/paths/field-fused';
import { type M3, type V3, attitude, bodyRate, headingError, readings, referenceDevice, toDevice, trueHeadingOf, worldField } from '../../../src/sim/scenario';
import { calibratedField, feedAccel, feedGyro, partsWith } from '../../helpers/engine-parts';
import { useGyroAttitude } from '../../../src/core/parts/heading-correction';

/** No declination, so magnetic headings are true ones; a 60° dip, 50 µT (horizontal 25 µT). */
const EARTH = worldField(0, 60, 50);

/**
 * A phone on attitude path `rAt` for `toMs`: accelerometer and gyroscope at 100 Hz, the field at
 * 10 Hz (Chrome) plus `magnetUt(tS)` (world frame), each field reading through the fused path.
 * Calls `check` after each field reading with the truth of the screen's top and the bent field's own heading.
 */
function run(
  p: EngineParts,
  rAt: (tS: number) => M3,
  toMs: number,
  magnetUt: (tS: number) => V3,
  check: (tMs: number, ok: boolean, truthDeg: number, bentDeg: number) => void,
): void {
  for (let t = 0; t <= toMs; t += 10) {
    const tS = t / 1000,
      r = rAt(tS);
    const { acc } = readings(r, EARTH);
    feedAccel(p, t, acc);
    feedGyro(p, t, bodyRate(rAt, tS, 0.001));
    if (t % 100 !== 0) continue;
    const d = magnetUt(tS);
    const bent: V3 = [EARTH[0] + d[0], EARTH[1] + d[1], EARTH[2] + d[2]];
    const m = calibratedField(p, t, toDevice(r, bent));
    const fused = useGyroAttitude(p, t, 'magnetometer');
    expect(fused).toBe(true);
    const ok = fieldFusedHeading(p, t, m);
    const bentHeadingDeg = (Math.atan2(bent[0], bent[1]) * 180) / Math.PI; // where the bent field says north is
    check(t, ok, trueHeadingOf(r, referenceDevice('screen-up', 0))!, (trueHeadingOf(r, referenceDevice('screen-up', 0))! - bentHeadingDeg + 360) % 360);
  }
}

const none = (): V3 => [0, 0, 0];

describe('field-fused path: the field as a heading measurement of the gyroscope-fused attitude', () => {
  it('the heading of a phone turning and swaying in the hand follows the truth within 2°', () => {
    const p = partsWith();
    // Turning at 40°/s while tipping ±20° and rolling ±15°.
    const rAt = (tS: number) => attitude(10 + 40 * tS, 20 * Math.sin(1.3 * tS), 15 * Math.sin(0.9 * tS + 0.5));
    let worst = 0,
      n = 0;
    run(p, rAt, 5000, none, (t, ok, truthDeg) => {
      if (t < 500) return;
      n++;
      worst = Math.max(worst, ok ? headingError(p.state.magneticHeadingDeg, truthDeg) : Infinity);
    });
    expect(n).toBeGreaterThan(40);
    expect(worst).toBeLessThan(2);
    expect(p.state.fused).toBe(true);
    expect(p.state.disturbed).toBe(false);
    expect(p.state.accuracyDeg).toBeGreaterThan(0);
  });

  it('a magnet brought near is flagged, and the gyroscope carries the heading through it: the bend is kept out', () => {
    const p = partsWith();
    // Turning slowly on a table; after 3 s a magnet on the table bends the field 30 µT east
    // (the bent field's north is 50° off), brought in over half a second, taken away after 3 s.
    const rAt = (tS: number) => attitude(200 + 5 * tS, 5, -3);
    const magnet = (tS: number): V3 => {
      const k = tS < 3 ? 0 : tS < 3.5 ? (tS - 3) / 0.5 : tS < 6 ? 1 : 0;
      return [30 * k, 0, 0];
    };
    let worstIn = 0,
      flagged = 0,
      inMagnet = 0,
      worstBend = 0;
    run(p, rAt, 7500, magnet, (t, ok, truthDeg, bendDeg) => {
      if (t < 3000 || t >= 6000) return;
      // Once it is fully in, every reading is flagged (on its way in it may pass for the Earth's a moment).
      if (t >= 3500) {
        inMagnet++;
        if (p.state.disturbed) flagged++;
      }
      worstBend = Math.max(worstBend, Math.abs(((bendDeg + 180) % 360) - 180));
      worstIn = Math.max(worstIn, ok ? headingError(p.state.magneticHeadingDeg, truthDeg) : Infinity);
    });
    expect(worstBend).toBeGreaterThan(45); // what following the field would have cost
    expect(worstIn).toBeLessThan(5);
    expect(inMagnet).toBeGreaterThan(20);
    expect(flagged).toBe(inMagnet);
    // Gone again: clean, and right.
    expect(p.state.disturbed).toBe(false);
  });

  it('a magnet that creeps in is rewound out at its onset: the pull it made before it was noticed is taken back', () => {
    const p = partsWith({ heading: { rewindS: 2 } });
    // Brought in slowly over 3 s from 6 s on (the local field learned, the heading verified): at
    // first it passes for the Earth's field and pulls the heading.
    const rAt = (tS: number) => attitude(200 + 5 * tS, 5, -3);
    const magnet = (tS: number): V3 => [30 * Math.min(1, Math.max(0, (tS - 6) / 3)), 0, 0];
    let before = NaN,
      after = NaN,
      rewoundAt = -1;
    run(p, rAt, 10_000, magnet, (t, ok, truthDeg) => {
      const errDeg = headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg);
      if (p.state.diagnostics.rewinds > 0 && rewoundAt < 0) {
        rewoundAt = t;
        after = errDeg;
      } else if (rewoundAt < 0) before = errDeg;
    });
    expect(rewoundAt).toBeGreaterThan(6000);
    expect(before).toBeGreaterThan(1); // it had pulled
    expect(after).toBeLessThan(before);
  });

  // A finding (reported to the lead): the same magnet creeping in 3 s after the start, before the
  // heading has been verified (verifyAfterS), is flagged for a moment and then taken for the
  // Earth's: the unverified heading that keeps disagreeing is realigned to it, and its field
  // becomes the new normal. At 10 s the heading is 50° off, unflagged, with a stated ± of 10°
  // that keeps shrinking (7° at 20 s). Which of the two was wrong cannot be told so early; the ±
  // claiming 10° for it is the part that is not honest.
  it.fails('a magnet that creeps in before the heading is verified is flagged, or the stated ± covers the error', () => {
    const p = partsWith();
    const rAt = (tS: number) => attitude(200 + 5 * tS, 5, -3);
    const magnet = (tS: number): V3 => [30 * Math.min(1, Math.max(0, (tS - 3) / 3)), 0, 0];
    let errDeg = NaN;
    run(p, rAt, 10_000, magnet, (t, ok, truthDeg) => {
      errDeg = headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg);
    });
    expect(errDeg).toBeGreaterThan(45); // the heading went with the magnet
    expect(p.state.disturbed || (p.state.accuracyDeg ?? 0) >= errDeg).toBe(true);
  });

  it('a field along gravity (a magnetic pole) starts no attitude and gives no heading, saying why', () => {
    const p = partsWith();
    const pole = worldField(0, 90, 58);
    const r = attitude(0, 0, 0);
    const { acc } = readings(r, pole);
    for (let t = 0; t <= 500; t += 10) {
      feedAccel(p, t, acc);
      feedGyro(p, t, [0, 0, 0]);
    }
    useGyroAttitude(p, 500, 'magnetometer');
    expect(fieldFusedHeading(p, 500, calibratedField(p, 500, toDevice(r, pole)))).toBe(false);
    expect(p.state.noHeadingReason).toBe('field-parallel-to-gravity');
    expect(p.attitude.ready).toBe(false);
  });

  it("a phone started inside a magnet's field shows no heading until a clean field has set one", () => {
    const p = partsWith();
    const rAt = () => attitude(120, 0, 0);
    // From the start a strong magnet (far beyond what the Earth's field could be here).
    const magnet = (tS: number): V3 => (tS < 3 ? [60, 20, -40] : [0, 0, 0]);
    let shownInMagnet = 0,
      rightAfter = 0;
    run(p, rAt, 6000, magnet, (t, ok, truthDeg) => {
      if (t < 3000 && ok) shownInMagnet++;
      if (t > 4500 && headingError(ok ? p.state.magneticHeadingDeg : null, truthDeg) < 2) rightAfter++;
    });
    expect(shownInMagnet).toBe(0);
    expect(rightAfter).toBeGreaterThan(10);
  });
});
