/**
 * The default paths (issue #12): the platform's own fused attitude (AbsoluteOrientationSensor,
 * iOS's compass) as the measurement the gyroscope fusion corrects itself by. Walks with known
 * truth (src/sim/walk.ts) whose platform heading is the true one plus an error we choose (a
 * magnet's bend, iOS's arbitrary first half second), against the same platform shown alone.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import type { EngineSettings } from '../../src/core/engine-settings';
import { northOfTopHeading } from '../../src/core/orientation';
import { attitude, headingError, rng, toDevice, trueHeadingOf } from '../../src/sim/scenario';
import { type WalkSpec, feedWalk, makeWalk, walkDefaults } from '../../src/sim/walk';

const rad = (d: number) => (d * Math.PI) / 180;

interface Out {
  tS: number;
  err: number;
  acc: number | null;
  disturbed: boolean;
}

function run(spec: Partial<WalkSpec> & { seed: number; seconds: number }, gyro: boolean, settings: Partial<EngineSettings> = {}): Out[] {
  const walk = makeWalk({ ...walkDefaults, ...spec });
  const e = new CompassEngine({ axisMode: spec.hold === 'upright' ? 'camera' : 'screen-up', ...settings });
  e.setManualDeclination(walkDefaults.declinationDeg);
  const out: Out[] = [];
  feedWalk(
    walk,
    e,
    (t) => {
      out.push({ tS: (t - 1000) / 1000, err: headingError(e.state.headingDeg, walk.truthAt(t)), acc: e.state.accuracyDeg, disturbed: e.state.disturbed });
    },
    { source: 'platform', gyro },
  );
  return out;
}

const mean = (xs: number[]) => xs.reduce((a, x) => a + x, 0) / xs.length;
const during = (o: Out[], a: number, b: number) => o.filter((x) => x.tS >= a && x.tS < b);
/** The platform's own jitter while walking: a degree or so, as Android's rotation vector shows. */
function jitter(seed: number): (tS: number) => number {
  const r = rng(seed);
  const phases = [r.uniform(), r.uniform()].map((p) => p * 2 * Math.PI);
  return (tS) => 1.2 * Math.sin(2 * Math.PI * 0.7 * tS + phases[0]) + 0.6 * Math.sin(2 * Math.PI * 2.3 * tS + phases[1]);
}

describe("the platform's heading with the gyroscope beside it", () => {
  it('clean: no worse than the platform alone (within 0.3°), not flagged, with an honest ±', () => {
    const spec = { seed: 21, seconds: 60, gyroBiasRadS: [rad(0.2), rad(-0.1), rad(0.3)] as [number, number, number], platformErrorDeg: jitter(1) };
    const fused = during(run(spec, true), 5, 60),
      alone = during(run(spec, false), 5, 60);
    const f = mean(fused.map((x) => x.err)),
      a = mean(alone.map((x) => x.err));
    console.log(`clean platform: fused ${f.toFixed(2)}°, alone ${a.toFixed(2)}°`);
    expect(f).toBeLessThanOrEqual(a + 0.3);
    expect(fused.filter((x) => x.disturbed).length / fused.length).toBeLessThan(0.02);
    expect(fused.filter((x) => x.acc !== null && x.err <= x.acc).length / fused.length).toBeGreaterThan(0.68);
  });

  it("a magnet bends the platform's heading 40° for 15 s while the gyroscope says the phone did not turn: the needle does not follow", () => {
    const bend = (tS: number) => (tS < 20 || tS > 35 ? 0 : 40 * Math.min(1, (tS - 20) / 0.5, (35 - tS) / 0.5));
    const j = jitter(2);
    const spec = {
      seed: 22,
      seconds: 60,
      gyroBiasRadS: [rad(0.2), rad(0.2), rad(-0.2)] as [number, number, number],
      platformErrorDeg: (tS: number) => j(tS) + bend(tS),
    };
    const fused = run(spec, true),
      alone = run(spec, false);
    // (The platform's way back, 34.5–35 s, passes through smaller bends, which are believed once near enough.)
    const inside = during(fused, 21, 34.5),
      after = during(fused, 40, 60);
    console.log(
      `bent platform: fused ${mean(inside.map((x) => x.err)).toFixed(2)}° during, worst ${Math.max(...inside.map((x) => x.err)).toFixed(2)}° (alone ${mean(during(alone, 21, 34.5).map((x) => x.err)).toFixed(2)}°), ${mean(after.map((x) => x.err)).toFixed(2)}° after`,
    );
    expect(Math.max(...inside.map((x) => x.err))).toBeLessThan(6);
    expect(mean(during(alone, 21, 34.5).map((x) => x.err))).toBeGreaterThan(30);
    expect(inside.filter((x) => x.disturbed).length / inside.length).toBeGreaterThan(0.9);
    expect(mean(after.map((x) => x.err))).toBeLessThan(2.5);
    // The ± covers the error while it rides through.
    expect(inside.filter((x) => x.acc !== null && x.err <= x.acc).length / inside.length).toBeGreaterThan(0.9);
  });

  it("iOS's first half second is an arbitrary heading: the fused heading takes the real one within a second of it", () => {
    const j = jitter(3);
    const spec = { seed: 23, seconds: 20, platformErrorDeg: (tS: number) => j(tS) + (tS < 0.5 ? 120 : 0) };
    const fused = run(spec, true);
    const settled = during(fused, 1.5, 20);
    console.log(`wrong start: worst error after 1.5 s ${Math.max(...settled.map((x) => x.err)).toFixed(2)}°`);
    expect(Math.max(...settled.map((x) => x.err))).toBeLessThan(6);
    expect(mean(settled.map((x) => x.err))).toBeLessThan(2.5);
  });

  it('without a gyroscope reading the platform is shown alone, with no accuracy claimed', () => {
    const spec = { seed: 24, seconds: 10, platformErrorDeg: jitter(4) };
    const alone = during(run(spec, false), 2, 10);
    expect(alone.every((x) => Number.isFinite(x.err))).toBe(true);
    expect(alone.every((x) => x.acc === null)).toBe(true);
  });
});

describe('iOS: webkitCompassHeading with devicemotion beside it', () => {
  it('the heading of the top edge and "up" give back magnetic north in the device frame, for any attitude but a top edge pointing up or down', () => {
    const r = rng(9);
    const out = new Float64Array(3);
    for (let i = 0; i < 500; i++) {
      const R = attitude(360 * r.uniform(), 170 * r.uniform() - 85, 180 * r.uniform() - 90);
      const up = toDevice(R, [0, 0, 1]),
        north = toDevice(R, [0, 1, 0]);
      const top = trueHeadingOf(R, [0, 1, 0]);
      // Within 10° of straight up or down the top edge has no heading to speak of.
      if (top === null || Math.abs(up[1]) > Math.cos(rad(10))) continue;
      expect(northOfTopHeading(out, up, top)).toBe(true);
      expect(Math.hypot(out[0] - north[0], out[1] - north[1], out[2] - north[2])).toBeLessThan(1e-9);
    }
    expect(northOfTopHeading(out, toDevice(attitude(10, 89.5, 0), [0, 0, 1]), 10)).toBe(false);
    expect(northOfTopHeading(out, [0, 0, 1], NaN)).toBe(false);
  });

  it("a magnet that turns iOS's compass 50° while rotationRate shows no turn does not turn the needle", () => {
    // A phone held flat, turning slowly; iOS's heading is bent from 10 s to 20 s.
    const e = new CompassEngine({ axisMode: 'screen-up' });
    let worst = 0,
      flagged = 0,
      n = 0;
    for (let t = 0; t <= 30_000; t += 10) {
      const tS = t / 1000,
        yaw = 30 + 3 * tS;
      const R = attitude(yaw, 5, -4);
      const acc = toDevice(R, [0, 0, 9.80665]);
      e.accelerometer(t, acc[0], acc[1], acc[2]);
      const w = rad(-3); // clockwise seen from above: about the device's up
      const upDev = toDevice(R, [0, 0, 1]);
      e.gyroscope(t, upDev[0] * w, upDev[1] * w, upDev[2] * w);
      if (t % 20 === 0) {
        const bend = tS >= 10 && tS < 20 ? 50 : 0;
        e.compassHeading(t, trueHeadingOf(R, [0, 1, 0])! + bend, 10);
        if (tS >= 11 && tS < 20) {
          worst = Math.max(worst, headingError(e.state.magneticHeadingDeg, trueHeadingOf(R, [0, 1, 0])!));
          if (e.state.disturbed) flagged++;
          n++;
        }
      }
    }
    console.log(`iOS bent compass: worst error ${worst.toFixed(2)}°, flagged ${((100 * flagged) / n).toFixed(0)}%`);
    expect(e.state.fused).toBe(true);
    expect(e.state.source).toBe('webkit');
    expect(worst).toBeLessThan(5);
    expect(flagged / n).toBeGreaterThan(0.9);
  });
});

describe('a late gyroscope is not a gone one', () => {
  it('a platform heading that arrives while the gyroscope is 0.3–1 s late waits (the attitude is kept), so a bend then is not taken whole', () => {
    // AbsoluteOrientationSensor and the Gyroscope reach a loaded page by separate channels: the
    // orientation's reading can come before the gyroscope's of the same moments.
    const e = new CompassEngine({ axisMode: 'screen-up' });
    const q = (h: number) => {
      const r = (-h * Math.PI) / 360;
      return [0, 0, Math.sin(r), Math.cos(r)] as const;
    };
    let t = 0;
    for (; t < 12_000; t += 20) {
      e.gyroscope(t, 0, 0, 1e-4 + (t % 7) * 1e-7);
      e.orientationQuaternion(t + 1, ...q(200), 'absolute-orientation');
    }
    expect(e.state.fused).toBe(true);
    // A magnet bends the platform 60° just as the gyroscope's readings run 400 ms behind.
    for (let k = 0; k < 20; k++, t += 20) e.orientationQuaternion(t + 1, ...q(260), 'absolute-orientation');
    for (let s = t - 400; s < t; s += 20) e.gyroscope(s, 0, 0, 1e-4);
    for (; t < 16_000; t += 20) {
      e.gyroscope(t, 0, 0, 1e-4 + (t % 7) * 1e-7);
      e.orientationQuaternion(t + 1, ...q(260), 'absolute-orientation');
    }
    const err = Math.abs(((e.state.magneticHeadingDeg! - 200 + 540) % 360) - 180);
    expect(e.state.magneticHeadingDeg).not.toBeNull();
    expect(err).toBeLessThan(3);
    expect(e.state.disturbed).toBe(true);
  });
});

// The growth gate, the take and bias learning are off by default (each failed the do-no-harm rule
// on the tyrex walks: docs/algorithms/platform-judge.md); each test below switches on the one it
// tests. The conflict ± is on by default.
describe('bend or correction: the platform judged by how its offset from the gyroscope moves (issue #22)', () => {
  const flat = (seed: number, extra: (tS: number) => number) => {
    const j = jitter(seed);
    return {
      seed,
      seconds: 60,
      gyroBiasRadS: [rad(0.1), rad(-0.1), rad(0.1)] as [number, number, number],
      platformErrorDeg: (tS: number) => j(tS) + extra(tS),
    };
  };

  it('a bend that ramps in over 5 s, every reading inside the gate, and lasts 10 s is kept out, and its end is taken back', () => {
    // 40° over 5 s while the phone walks and turns: 8°/s, under the 3σ gate reading by reading.
    const bend = (tS: number) => (tS < 20 ? 0 : tS < 25 ? 8 * (tS - 20) : tS < 35 ? 40 : tS < 35.5 ? 40 * (1 - (tS - 35) / 0.5) : 0);
    const fused = run(flat(31, bend), true, { platformJudge: { gateGrowth: true } });
    const inside = during(fused, 20, 36),
      after = during(fused, 39, 60);
    const worst = Math.max(...inside.map((x) => x.err));
    console.log(`ramped bend: worst ${worst.toFixed(2)}° during, ${mean(after.map((x) => x.err)).toFixed(2)}° after`);
    expect(worst).toBeLessThan(6);
    expect(mean(after.map((x) => x.err))).toBeLessThan(2.5);
  });

  it('a verified heading that was wrong (the platform 60° off for 20 s, then right) is undone once the platform has stayed right (the take, off by default), and the ± says so meanwhile', () => {
    const spec = flat(32, (tS) => (tS < 20 ? 60 : 0));
    const fused = run(spec, true, { platformJudge: { takeSteady: true } });
    // Taken once it has been steady for as long as the wrong one was agreed with, 15 s at most.
    const conflict = during(fused, 21, 36),
      taken = during(fused, 40, 60);
    console.log(
      `wrong verdict: ${mean(conflict.map((x) => x.err)).toFixed(1)}° while in doubt with ± ≥ ${Math.min(...conflict.map((x) => x.acc ?? Infinity)).toFixed(1)}°, ${mean(taken.map((x) => x.err)).toFixed(2)}° once taken`,
    );
    // Before: the wrong heading was kept for the rest of the walk (the gyroscope carried it).
    expect(Math.max(...taken.map((x) => x.err))).toBeLessThan(5);
    // While the two disagree, no confident needle: the ± reaches about ¾ of the way to the platform's
    // level (the default platformConflictShare), and with a share of 1 covers the true heading.
    expect(conflict.every((x) => x.acc !== null && x.acc >= 0.65 * 60)).toBe(true);
    const whole = during(run(spec, true, { platformJudge: { takeSteady: true }, accuracy: { platformConflictShare: 1 } }), 21, 36);
    expect(whole.every((x) => x.acc !== null && x.err <= x.acc)).toBe(true);
  });

  it('without the take (the default) the wrong heading is kept, but never with a confident needle', () => {
    const off = during(
      run(
        flat(32, (tS) => (tS < 20 ? 60 : 0)),
        true,
      ),
      21,
      60,
    );
    console.log(`wrong verdict, no take: ${mean(off.map((x) => x.err)).toFixed(1)}°, ± ≥ ${Math.min(...off.map((x) => x.acc ?? Infinity)).toFixed(1)}°`);
    expect(off.every((x) => !Number.isFinite(x.err) || (x.acc !== null && x.acc >= 0.65 * 60))).toBe(true);
  });

  it('a platform that stays 50° off the gyroscope-carried heading for 20 s: a ± of at least 25° covering the truth and ¾ of the gap (both, at a share of 1), or no heading', () => {
    const spec = flat(33, (tS) => (tS >= 25 && tS < 45 ? 50 : 0));
    const confidentIn = (fused: Out[], coverBoth: boolean) => {
      const off = during(fused, 26, 45);
      let confident = 0;
      for (const x of off) {
        if (!Number.isFinite(x.err)) continue; // no heading: allowed
        // err is the needle's error against the truth; the platform stands 50° from the truth.
        const coversTruth = x.acc !== null && x.err <= x.acc;
        const coversPlatform = x.acc !== null && Math.min(Math.abs(x.err - 50), Math.abs(x.err + 50)) <= x.acc;
        const reaches = x.acc !== null && x.acc >= Math.max(25, 0.7 * 50);
        if (!(reaches && coversTruth && (coversPlatform || !coverBoth))) {
          confident++;
          console.log(`confident at ${x.tS.toFixed(2)} s: error ${x.err.toFixed(1)}°, ± ${x.acc}`);
        }
      }
      console.log(
        `50° for 20 s: ${confident} of ${off.length} readings with a confident needle, ± from ${Math.min(...off.map((x) => x.acc ?? Infinity)).toFixed(1)}°`,
      );
      return confident;
    };
    expect(confidentIn(run(spec, true), false)).toBe(0);
    expect(confidentIn(run(spec, true, { accuracy: { platformConflictShare: 1 } }), true)).toBe(0);
  });

  it("the gyroscope's bias is learned from a clean platform heading", () => {
    const biasZ = rad(0.4);
    const walk = makeWalk({ ...walkDefaults, ...flat(34, () => 0), gyroBiasRadS: [0, 0, biasZ] });
    const e = new CompassEngine({ axisMode: 'screen-up', platform: { learnBias: true } });
    feedWalk(walk, e, () => {}, { source: 'platform', gyro: true });
    const learnedDegS = (e.gyroBiasRadS[2] * 180) / Math.PI;
    console.log(`bias learned ${learnedDegS.toFixed(3)} °/s of 0.4`);
    expect(Math.abs(learnedDegS - 0.4)).toBeLessThan(0.15);
  });
});
