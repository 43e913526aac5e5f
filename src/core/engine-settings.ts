/**
 * The engine's settings, grouped by the part each group tunes (x-io Fusion's style: every part
 * has its settings with units in their names, and its defaults in its own module). The host's
 * choices (axis, formulation, gyroscope, background calibration, course mode) stand first; every
 * other group is a partial of its part's settings, merged over that part's defaults.
 */
import type { AccuracySettings } from './accuracy';
import type { AttitudeSettings } from './attitude';
import type { AxisSelectSettings } from './axis-select';
import type { CalibratorSettings } from './calibration/calibrator';
import type { CourseSettings } from './course';
import type { CourseMode } from './engine-state';
import type { AxisMode } from './frames';
import type { GravitySettings } from './gravity';
import type { HeadingFilterSettings } from './heading-filter';
import type { InterferenceSettings } from './interference';
import type { AttitudeInputSettings } from './parts/attitude-inputs';
import type { CalibrationFeedSettings } from './parts/calibration-feed';
import type { HeadingSettings } from './parts/heading-correction';
import type { LocalFieldSettings } from './parts/local-field';
import type { ReadingAgeSettings } from './parts/reading-clocks';
import type { RefusalSettings } from './parts/refusals';
import type { FieldFusionSettings } from './paths/field-fused';
import type { PlatformFusionSettings } from './paths/platform';
import type { TiltCompassSettings } from './paths/tilt-compass';
import type { PlatformJudgeSettings } from './platform-judge';
import type { ReadingCheckSettings } from './reading-check';
import type { RewindSettings } from './rewind';
import type { StillnessSettings } from './stillness';
import type { TiltSettings } from './tilt';

export type Formulation = 'vector' | 'euler';

export interface EngineSettings {
  axisMode: AxisMode;
  formulation: Formulation;
  /** Fuse the gyroscope when there is one (`compass replay --no-gyro` leaves it out). */
  gyroFusion: boolean;
  /** Calibrate in the background from the raw readings (`compass replay --no-calibration` turns it off). */
  backgroundCalibration: boolean;
  courseMode: CourseMode;

  /** What a reading must look like to be used (reading-check.ts). */
  readings: Partial<ReadingCheckSettings>;
  /** When refused readings mean no heading, and how a unit error is told (parts/refusals.ts). */
  refusals: Partial<RefusalSettings>;
  /** How old the accelerometer and the gyroscope may be at a heading measurement (parts/reading-clocks.ts). */
  ages: Partial<ReadingAgeSettings>;
  gravity: Partial<GravitySettings>;
  tilt: Partial<TiltSettings>;
  axis: Partial<AxisSelectSettings>;
  /** The heading filter of the tilt compass and of the platform's compasses without a gyroscope. */
  filter: Partial<HeadingFilterSettings>;
  /** Interference gates with the gyroscope fused, and without it (see interference.ts). */
  interference: Partial<InterferenceSettings>;
  interferenceWithoutGyro: Partial<InterferenceSettings>;
  /** What the dip may teach the local field, and how much slack it is given (parts/local-field.ts). */
  localField: Partial<LocalFieldSettings>;
  attitude: Partial<AttitudeSettings>;
  /** How far the accelerometer is believed in the fusion, and the gyroscope's bias while still (parts/attitude-inputs.ts). */
  attitudeInputs: Partial<AttitudeInputSettings>;
  stillness: Partial<StillnessSettings>;
  rewind: Partial<RewindSettings>;
  /** The field as a heading measurement of the gyroscope-fused attitude (paths/field-fused.ts). */
  fieldFusion: Partial<FieldFusionSettings>;
  /** The field without a gyroscope (paths/tilt-compass.ts). */
  tiltCompass: Partial<TiltCompassSettings>;
  /** The platform's own attitude as the fusion's measurement (paths/platform.ts). */
  platform: Partial<PlatformFusionSettings>;
  /** Which platform headings are believed, judged against the gyroscope (platform-judge.ts). */
  platformJudge: Partial<PlatformJudgeSettings>;
  /** Re-processing at a disturbance's onset, and when a heading is too uncertain to draw (parts/heading-correction.ts). */
  heading: Partial<HeadingSettings>;
  course: Partial<CourseSettings>;
  accuracy: Partial<AccuracySettings>;
  calibrator: Partial<CalibratorSettings>;
  /** Which readings teach the calibration, and what a calibration leaves (parts/calibration-feed.ts). */
  calibrationFeed: Partial<CalibrationFeedSettings>;
}

export const defaultEngineSettings: Readonly<EngineSettings> = {
  axisMode: 'auto',
  formulation: 'vector',
  gyroFusion: true,
  backgroundCalibration: true,
  courseMode: 'offer',
  readings: {},
  refusals: {},
  ages: {},
  gravity: {},
  tilt: {},
  axis: {},
  filter: {},
  interference: {},
  interferenceWithoutGyro: {},
  localField: {},
  attitude: {},
  attitudeInputs: {},
  stillness: {},
  rewind: {},
  fieldFusion: {},
  tiltCompass: {},
  platform: {},
  platformJudge: {},
  heading: {},
  course: {},
  accuracy: {},
  calibrator: {},
  calibrationFeed: {},
};
