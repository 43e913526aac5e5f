/**
 * The tyrex walks kept in tests/traces/tyrex/ (walks.json marks them `inTests`): one walk per
 * phone × motion, clean and disturbed, by all three people, each replayed with its day's
 * calibration on the truth's axis and scored against motion capture from the first truth + 5 s.
 *
 * What this can and cannot show: the engine's thresholds and time constants were chosen by
 * cross-validation over people on the whole set of 31 walks (bench/cross-validate.ts, figures in
 * the README), so these walks took part in that choice. This guards the behaviour against
 * regressions; the validation is the held-out figures of the cross-validation (and the held-out
 * set the project does not have). Where a walk falls short of issue #11's targets, the shortfall
 * is asserted as it stands, named below with its reason, so that it cannot quietly grow.
 */
import { describe, expect, it } from 'vitest';
import { nodeMagneticModel } from '../../src/cli/node-model';
import { TARGET_MAE_DEG, categoryOf, scoreWalk } from '../../src/eval/walks';
import { TEST_WALKS, loadWalks } from '../../src/cli/walk-files';

const walks = loadWalks(TEST_WALKS, (w) => w.inTests);
const model = nodeMagneticModel();

/** Known shortfalls: the bound asserted instead of the target, and why. */
const SHORT: Record<string, { fusedMaeDeg?: number; fusedCoverage?: number; noGyroCoverageShown?: number; why: string }> = {
  Guillaume_iPhone4S_NoDist_Texting: { fusedMaeDeg: 3.8, why: 'the day-2 calibration leaves the iPhone 4S with a 5 µT spread in |B| through the walk: 3.6° against a 3.5° target' },
  Guillaume_iPhone5_NoDist_AR: { fusedMaeDeg: 5.7, fusedCoverage: 0.45, why: 'a steady 5-6° error for most of the walk that no term of the accuracy model sees (|B| and dip look clean)' },
  Thibaud_Nexus5_Dist_Texting: { noGyroCoverageShown: 0.6, why: 'without a gyroscope, bends that pass every gate (|B| and dip within the local field\'s) are followed and nothing widens the ± for them' },
  Jakob_iPhone5_Dist_Texting: { noGyroCoverageShown: 0.64, why: 'as above: bends below the gates, without a gyroscope to disagree with' },
};

describe('tyrex walks (subset): every path against motion capture', () => {
  it('the subset is all there: 15 walks, each with its calibration', () => {
    expect(walks.length).toBe(15);
    for (const w of walks) expect(w.calibration).not.toBeNull();
  });

  for (const { entry, trace, calibration } of walks) {
    const limit = TARGET_MAE_DEG[categoryOf(entry)];
    const short = SHORT[entry.walk];
    it(`${entry.walk} (${categoryOf(entry)}): fused beats the plain compass${short?.fusedMaeDeg ? '' : ` and ${limit}°`}; without a gyroscope within 1° of it; the stated accuracy honest`, () => {
      const s = scoreWalk(entry, trace, calibration, model);
      const line = (name: string, x: typeof s.fused) => `${name} ${x.maeDeg.toFixed(2)}° (${x.missing} of ${x.n} without a heading), covered ${(x.coverage * 100).toFixed(0)}%, stated median ${x.medianStatedDeg.toFixed(1)}° vs p68 error ${x.errorP68Deg.toFixed(1)}°, flagged ${(x.flaggedShare * 100).toFixed(0)}%`;
      console.log(`${entry.walk}: ${line('fused', s.fused)}; ${line('no gyroscope', s.noGyro)}; plain ${s.plain.maeDeg.toFixed(2)}°; the phone's own ${entry.phoneOwnMaeDeg}°, best published ${entry.bestPublishedMaeDeg}°${short ? ` — short: ${short.why}` : ''}`);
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
  }
});
