/**
 * The tyrex walks kept in tests/traces/tyrex/ (walks.json marks them `inTests`): one walk per
 * phone × motion, clean and disturbed, by all three people, each replayed with its day's
 * calibration on the truth's axis and scored against motion capture from the first truth + 5 s.
 *
 * What this can and cannot show: the engine's thresholds and time constants were chosen by
 * cross-validation over people on the whole set of 31 walks (bench/cross-validate.ts, figures in
 * docs/evaluation.md), so these walks took part in that choice. This guards the behaviour against
 * regressions; the validation is the held-out figures of the cross-validation (and the held-out
 * set the project does not have). Where a walk falls short of issue #11's targets, the shortfall
 * is asserted as it stands, named below with its reason, so that it cannot quietly grow.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { nodeMagneticModel } from '../../src/node/node-model';
import { TARGET_MAE_DEG, type WalkScores, categoryOf, scoreWalk } from '../../src/eval/walks';
import { TEST_WALKS, loadWalks } from '../../src/node/walk-files';

const walks = loadWalks(TEST_WALKS, (w) => w.inTests);
const model = nodeMagneticModel();

/** Known shortfalls: the bound asserted instead of the target, and why. */
const SHORT: Record<string, { fusedMaeDeg?: number; fusedCoverage?: number; noGyroCoverageShown?: number; why: string }> = {
  Guillaume_iPhone4S_NoDist_Texting: { fusedMaeDeg: 3.8, why: 'the day-2 calibration leaves the iPhone 4S with a 5 µT spread in |B| through the walk: 3.6° against a 3.5° target' },
  Guillaume_iPhone5_NoDist_AR: { fusedMaeDeg: 5.7, fusedCoverage: 0.45, why: 'a steady 5-6° error for most of the walk that no term of the accuracy model sees (|B| and dip look clean)' },
  // 67.9% when set (2026-12-17, issue #23: the no-gyroscope ± now counts the field's mismatch beyond its own scatter, which
  // brought Thibaud_Nexus5_Dist_Texting and Jakob_iPhone5_Dist_AR over 68%).
  Jakob_iPhone5_Dist_Texting: { noGyroCoverageShown: 0.66, why: 'without a gyroscope, bends that pass every gate (|B| and dip within the local field\'s) are followed, and the ± widens for most of them but not all' },
};

/**
 * Shortfalls on the default paths (the platform's own orientation with the gyroscope): the bound
 * asserted instead of issue #12's targets, and why. `maeDeg`: instead of "no worse than the
 * platform alone" (clean: +0.3°; disturbed: half); `coverage`: instead of 68%; `missing`: instead
 * of a heading on 99% of readings. Each bound is the figure measured when it was set, less (or
 * more) a little (issue #22's defaults, the conflict ± alone, 2026-12-17: MAE 6.0, 15.0, 6.7,
 * 15.6, 19.6°; coverage 50.6, 52.9, 3.0, 3.8, 57.4, 59.8%; without a heading 8.9, 8.4, 2.1% in
 * the order below), so that a shortfall cannot quietly grow. The growth gate, the take and bias
 * learning (off by default: docs/algorithms/platform-judge.md) would close some of these and
 * open others.
 */
const SHORT_PLATFORM: Record<string, { maeDeg?: number; coverage?: number; missing?: number; why: string }> = {
  Guillaume_Nexus5_Dist_AR: { maeDeg: 6.5, why: "the bends there are slow enough to be followed part of the way: 6.0° against the platform's 8.8°, not half" },
  Guillaume_iPhone4S_Dist_Texting: { maeDeg: 15.5, coverage: 0.49, why: 'CoreMotion ramps 36° over 4 s (slow enough to be followed), then snaps back, and a verified heading does not follow the snap: 15° against 9.3°; the ± covers the other level while the two disagree, 50.6% in all (48.2% before)' },
  Guillaume_iPhone5_NoDist_AR: { maeDeg: 7, coverage: 0.51, why: "the platform's own 6° error is a bias the gyroscope cannot see; the fusion adds half a degree of lag on the upright swings" },
  Guillaume_iPhone5_NoDist_RunningHand: { coverage: 0.028, why: 'CoreMotion drifts about 1.5°/s from the start while running; no measurement here can tell a steady drift from the truth, so the ± covers 3.0% of it' },
  Jakob_iPhone4S_Dist_AR: { missing: 0.1, why: 'no heading for 9% of the walk: the platform and the gyroscope-carried heading disagree by more than the ± can state (90°)' },
  Jakob_iPhone4S_NoDist_RunningHand: { coverage: 0.036, why: "as above: CoreMotion's heading 44° off and drifting for the whole run; the ± covers 3.8% of it" },
  Jakob_iPhone5_Dist_Texting: { maeDeg: 16, coverage: 0.56, missing: 0.095, why: 'the platform is bent by up to 100° for most of the walk, with short returns: 15.6° against 29°, not half; no heading for 8% (a disagreement past what the ± can state)' },
  Thibaud_Nexus5_Dist_Texting: { maeDeg: 20, coverage: 0.58, missing: 0.03, why: 'long bends whose returns the judge does not believe: 19.6° against 28.9°, not half; no heading for 2% (a disagreement past what the ± can state)' },
};

describe('tyrex walks (subset)', () => {
  it('the subset is all there: 15 walks, each with its calibration', () => {
    expect(walks.length).toBe(15);
    for (const w of walks) expect(w.calibration).not.toBeNull();
  });

  for (const { entry, trace, calibration } of walks) {
    const limit = TARGET_MAE_DEG[categoryOf(entry)];
    const short = SHORT[entry.walk];
    const shortPlatform = SHORT_PLATFORM[entry.walk];

    describe(`${entry.walk} (${categoryOf(entry)}), against motion capture`, () => {
      // Every path of the walk replayed once (the engine, without a gyroscope, the plain compass,
      // the platform alone and with the gyroscope); the tests below each assert on these figures.
      let s: WalkScores;
      beforeAll(() => { s = scoreWalk(entry, trace, calibration, model); }, 300_000);

      it(`fused beats the plain compass${short?.fusedMaeDeg ? '' : ` and ${limit}°`}; without a gyroscope within 1° of it; the stated accuracy honest`, () => {
        const line = (name: string, x: typeof s.fused) => `${name} ${x.maeDeg.toFixed(2)}° (${x.missing} of ${x.n} without a heading), covered ${(x.coverage * 100).toFixed(1)}%, stated median ${x.medianStatedDeg.toFixed(1)}° vs p68 error ${x.errorP68Deg.toFixed(1)}°, flagged ${(x.flaggedShare * 100).toFixed(0)}%`;
        console.log(`${entry.walk}: ${line('fused', s.fused)}; ${line('no gyroscope', s.noGyro)}, of those shown covered ${(s.noGyro.coverageShown * 100).toFixed(1)}%; plain ${s.plain.maeDeg.toFixed(2)}°; the phone's own ${entry.phoneOwnMaeDeg}°, best published ${entry.bestPublishedMaeDeg}°${short ? ` — short: ${short.why}` : ''}`);
        // With a gyroscope there is a heading all the time, but for the odd moment when the
        // reference direction points almost straight down (an upright phone lowered: its camera's
        // heading means nothing then) and the stated accuracy passes 90°.
        expect(s.fused.missing / s.fused.n).toBeLessThan(0.002);
        expect(s.fused.maeDeg).toBeLessThan(s.plain.maeDeg);
        expect(s.fused.maeDeg).toBeLessThanOrEqual(short?.fusedMaeDeg ?? limit);
        // Without a gyroscope: no worse than the plain compass on the readings it gives a heading for,
        // and it gives one for every reading of a clean walk (a heading is withheld only where the
        // field is bent too far to follow).
        expect(s.noGyro.maeDeg).toBeLessThanOrEqual(s.plain.maeDeg + 1);
        if (!entry.disturbed) expect(s.noGyro.missing / s.noGyro.n).toBeLessThan(0.01);
        expect(s.fused.coverage).toBeGreaterThanOrEqual(short?.fusedCoverage ?? 0.68);
        // Without a gyroscope, of the headings it shows (where it shows none, nothing misleads).
        expect(s.noGyro.coverageShown).toBeGreaterThanOrEqual(short?.noGyroCoverageShown ?? 0.68);
        // Clean walks are not flagged as disturbed most of the time (a selection that admits
        // readings at some headings only pulls the heading off).
        if (!entry.disturbed) expect(s.fused.flaggedShare).toBeLessThan(0.1);
      });

      it(`the default path (the platform's orientation with the gyroscope beside it): no worse than the platform alone${entry.disturbed ? ' and on a disturbed walk half its error' : ''}; the ± honest`, () => {
        const alone = s.platformAlone!, fused = s.platformFused!;
        console.log(`${entry.walk}: platform alone ${alone.maeDeg.toFixed(2)}°, with the gyroscope ${fused.maeDeg.toFixed(2)}° (${fused.missing} of ${fused.n} without a heading), covered ${(fused.coverage * 100).toFixed(1)}%, flagged ${(fused.flaggedShare * 100).toFixed(0)}%${shortPlatform ? ` — short: ${shortPlatform.why}` : ''}`);
        expect(fused.missing / fused.n).toBeLessThan(shortPlatform?.missing ?? 0.01);
        const target = entry.disturbed ? alone.maeDeg / 2 : alone.maeDeg + 0.3;
        expect(fused.maeDeg).toBeLessThanOrEqual(shortPlatform?.maeDeg ?? target);
        expect(fused.coverage).toBeGreaterThanOrEqual(shortPlatform?.coverage ?? 0.68);
        if (!entry.disturbed) expect(fused.flaggedShare).toBeLessThan(0.1);
      });
    });
  }
});

/**
 * Known shortfalls at the browser's rates (each stream as Chrome delivers it: the magnetometer at
 * 10 Hz, the accelerometer and gyroscope at 60 Hz, src/core/browser-rates.ts): the bound asserted
 * instead of the target, and why.
 */
const SHORT_BROWSER: Record<string, { fusedMaeDeg?: number; fusedCoverage?: number; noGyroCoverageShown?: number; why: string }> = {
  // Measured 2026-12-17 (issue #23): 5.16°, covered 53.7% (the bound a little under).
  Guillaume_iPhone5_NoDist_AR: { fusedMaeDeg: 5.4, fusedCoverage: 0.5, why: 'as at the recorded rates: a steady 5-6° error for most of the walk that no term of the accuracy model sees' },
};

describe('tyrex walks (subset) at the browser\'s rates', () => {
  for (const { entry, trace, calibration } of walks) {
    const limit = TARGET_MAE_DEG[categoryOf(entry)];
    const short = SHORT_BROWSER[entry.walk];
    describe(`${entry.walk} (${categoryOf(entry)}) at 10 Hz / 60 Hz, against motion capture`, () => {
      let s: WalkScores;
      beforeAll(() => {
        s = scoreWalk(entry, trace, calibration, model, {}, 'browser');
      }, 300_000);

      it(`fused beats the plain compass on the same readings${short?.fusedMaeDeg ? '' : ` and ${limit}°`}; without a gyroscope within 1° of it and shown at least half the time; the stated accuracy honest`, () => {
        const shown = 1 - s.noGyro.missing / s.noGyro.n;
        console.log(
          `${entry.walk} at browser rates: fused ${s.fused.maeDeg.toFixed(2)}° covered ${(s.fused.coverage * 100).toFixed(1)}%; no gyroscope ${s.noGyro.maeDeg.toFixed(2)}° shown ${(shown * 100).toFixed(0)}%, of those covered ${(s.noGyro.coverageShown * 100).toFixed(1)}%; plain ${s.plain.maeDeg.toFixed(2)}°; best published ${entry.bestPublishedMaeDeg}°${short ? ` — short: ${short.why}` : ''}`,
        );
        expect(s.fused.missing / s.fused.n).toBeLessThan(0.002);
        expect(s.fused.maeDeg).toBeLessThan(s.plain.maeDeg);
        expect(s.fused.maeDeg).toBeLessThanOrEqual(short?.fusedMaeDeg ?? limit);
        // Issue #23: without a gyroscope, no worse than the plain compass on the same readings by
        // more than 1°, and a heading at least half the time (one withheld is said, not drawn).
        expect(s.noGyro.maeDeg).toBeLessThanOrEqual(s.plain.maeDeg + 1);
        expect(shown).toBeGreaterThanOrEqual(0.5);
        if (!entry.disturbed) expect(s.noGyro.missing / s.noGyro.n).toBeLessThan(0.01);
        expect(s.fused.coverage).toBeGreaterThanOrEqual(short?.fusedCoverage ?? 0.68);
        expect(s.noGyro.coverageShown).toBeGreaterThanOrEqual(short?.noGyroCoverageShown ?? 0.68);
        if (!entry.disturbed) expect(s.fused.flaggedShare).toBeLessThan(0.1);
      });
    });
  }
});
