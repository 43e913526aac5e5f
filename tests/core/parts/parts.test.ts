import { describe, expect, it } from 'vitest';
import { defaultAccuracySettings } from '../../../src/core/accuracy';
import { defaultAttitudeSettings } from '../../../src/core/attitude';
import { defaultAxisSelectSettings } from '../../../src/core/axis-select';
import { defaultCalibratorSettings } from '../../../src/core/calibration/calibrator';
import { defaultCourseSettings } from '../../../src/core/course';
import { type EngineSettings, defaultEngineSettings } from '../../../src/core/engine-settings';
import { defaultGravitySettings } from '../../../src/core/gravity';
import { defaultHeadingFilterSettings } from '../../../src/core/heading-filter';
import { defaultInterferenceSettings, defaultInterferenceSettingsWithoutGyro } from '../../../src/core/interference';
import { defaultAttitudeInputSettings } from '../../../src/core/parts/attitude-inputs';
import { defaultCalibrationFeedSettings } from '../../../src/core/parts/calibration-feed';
import { defaultHeadingSettings } from '../../../src/core/parts/heading-correction';
import { defaultLocalFieldSettings } from '../../../src/core/parts/local-field';
import type { EngineParts } from '../../../src/core/parts/parts';
import { defaultReadingAgeSettings } from '../../../src/core/parts/reading-clocks';
import { referenceHeading } from '../../../src/core/parts/reference-heading';
import { defaultFieldFusionSettings } from '../../../src/core/paths/field-fused';
import { defaultPlatformFusionSettings } from '../../../src/core/paths/platform';
import { defaultTiltCompassSettings } from '../../../src/core/paths/tilt-compass';
import { defaultPlatformJudgeSettings } from '../../../src/core/platform-judge';
import { defaultReadingCheckSettings } from '../../../src/core/reading-check';
import { defaultRefusalSettings } from '../../../src/core/parts/refusals';
import { defaultRewindSettings } from '../../../src/core/rewind';
import { defaultStillnessSettings } from '../../../src/core/stillness';
import { defaultTiltSettings } from '../../../src/core/tilt';
import { attitude, headingError, readings, referenceDevice, trueHeadingOf, worldField } from '../../../src/sim/scenario';
import { feedAccel, feedField, partsWith } from '../../helpers/engine-parts';

type Group = Exclude<keyof EngineSettings, 'axisMode' | 'formulation' | 'gyroFusion' | 'backgroundCalibration' | 'courseMode'>;

/** Each settings group: its part's documented defaults, and where the part keeps the merged settings. */
const GROUPS: Record<Group, [Readonly<object>, (p: EngineParts) => object][]> = {
  readings: [[defaultReadingCheckSettings, (p) => p.readings]],
  refusals: [[defaultRefusalSettings, (p) => p.refusals.settings]],
  ages: [[defaultReadingAgeSettings, (p) => p.clocks.settings]],
  gravity: [[defaultGravitySettings, (p) => p.gravity.settings]],
  tilt: [[defaultTiltSettings, (p) => p.tiltSettings]],
  axis: [[defaultAxisSelectSettings, (p) => p.axisSelect.settings]],
  filter: [[defaultHeadingFilterSettings, (p) => p.filter.settings]],
  interference: [[defaultInterferenceSettings, (p) => p.interference.settings]],
  interferenceWithoutGyro: [[defaultInterferenceSettingsWithoutGyro, (p) => p.interference.settingsWithoutGyro]],
  localField: [[defaultLocalFieldSettings, (p) => p.localField]],
  attitude: [[defaultAttitudeSettings, (p) => p.attitude.settings]],
  attitudeInputs: [[defaultAttitudeInputSettings, (p) => p.attitudeInputs]],
  stillness: [[defaultStillnessSettings, (p) => p.stillness.settings]],
  rewind: [[defaultRewindSettings, (p) => p.rewind.settings]],
  fieldFusion: [[defaultFieldFusionSettings, (p) => p.fieldFusion]],
  tiltCompass: [[defaultTiltCompassSettings, (p) => p.tiltCompass.settings]],
  platform: [[defaultPlatformFusionSettings, (p) => p.platform.settings]],
  platformJudge: [[defaultPlatformJudgeSettings, (p) => p.platformJudge.settings]],
  // One group, two parts: the correction and the reference heading read the same settings.
  heading: [
    [defaultHeadingSettings, (p) => p.correction.settings],
    [defaultHeadingSettings, (p) => p.reference.settings],
  ],
  course: [[defaultCourseSettings, (p) => p.course.settings]],
  accuracy: [[defaultAccuracySettings, (p) => p.accuracy.settings]],
  calibrator: [[defaultCalibratorSettings, (p) => p.feed.calibrator!.settings]],
  calibrationFeed: [[defaultCalibrationFeedSettings, (p) => p.feed.settings]],
};

/** The first numeric setting of a part, and a value it does not have by default. */
function numericKey(defaults: Readonly<object>): [string, number] {
  const [key, value] = Object.entries(defaults).find(([, v]) => typeof v === 'number')!;
  return [key, (value as number) * 2 + 1];
}

describe('engine parts: each part made from its own settings group', () => {
  it('every settings group of the engine reaches its part', () => {
    const groups = Object.keys(defaultEngineSettings).filter((k) => typeof (defaultEngineSettings as Record<string, unknown>)[k] === 'object');
    expect(groups.sort()).toEqual(Object.keys(GROUPS).sort());
  });

  it('with no overrides every part has its documented defaults', () => {
    const p = partsWith();
    for (const [group, places] of Object.entries(GROUPS)) for (const [defaults, at] of places) expect(at(p), group).toEqual(defaults);
  });

  it('one key overridden in one group changes that key only; every other setting of every part stays its default', () => {
    for (const [group, places] of Object.entries(GROUPS) as [Group, (typeof GROUPS)[Group]][]) {
      const [key, value] = numericKey(places[0][0]);
      const p = partsWith({ [group]: { [key]: value } } as Partial<EngineSettings>);
      for (const [other, otherPlaces] of Object.entries(GROUPS)) {
        for (const [defaults, at] of otherPlaces)
          expect(at(p), `${group}.${key} → ${other}`).toEqual(other === group ? { ...defaults, [key]: value } : defaults);
      }
    }
  });

  it("the host's choices: the Euler formulation gives the same physical heading; a forced camera axis; no background calibration; the course mode", () => {
    const field = worldField(0, 60, 50);
    const r = attitude(140, 35, -25);
    for (const formulation of ['vector', 'euler'] as const) {
      const p = partsWith({ formulation });
      const { mag, acc } = readings(r, field);
      expect(referenceHeading(p, p.tilt, 0, Float64Array.from(mag), Float64Array.from(acc), 'magnetometer', false, false)).toBe(true);
      expect(headingError(p.state.magneticHeadingDeg, trueHeadingOf(r, referenceDevice('screen-up', 0))!)).toBeLessThan(1e-6);
    }
    expect(partsWith({ axisMode: 'camera' }).state.axis).toBe('camera');
    expect(partsWith({ axisMode: 'screen-up' }).state.axis).toBe('screen-up');
    expect(partsWith({ backgroundCalibration: false }).feed.calibrator).toBeNull();
    expect(partsWith().feed.calibrator).not.toBeNull();
    expect(partsWith({ courseMode: 'vehicle' }).trueNorth.courseMode).toBe('vehicle');
  });

  it('two sets of parts share nothing: readings fed to one leave the other as new', () => {
    const a = partsWith(),
      b = partsWith();
    const { mag, acc } = readings(attitude(60, 0, 0), worldField(0, 60, 50));
    for (let t = 0; t <= 1000; t += 20) {
      feedAccel(a, t, acc);
      feedField(a, t, mag);
    }
    expect(headingError(a.state.magneticHeadingDeg, 60)).toBeLessThan(0.5);
    expect(b.state.magneticHeadingDeg).toBeNull();
    expect(b.gravity.have).toBe(false);
    expect(b.interference.localFieldUt).toBeNaN();
    expect(b.feed.calibrator!.buffer.size).toBe(0);
    expect(b.state.noHeadingReason).toBe('no-magnetometer');
  });
});
