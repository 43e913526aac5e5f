/**
 * The engine's parts, explicit: every filter, judge and clock the heading paths work with, each
 * made from its own settings. The paths (../paths/) and the composer (../engine.ts) take this
 * object, never the class; what each path keeps of its own lives in its own small state.
 */
import { type AccuracyInputs, type AccuracyState, createAccuracy, createAccuracyInputs } from '../accuracy';
import { type AttitudeState, type HeadingInnovation, createAttitude, createHeadingInnovation } from '../attitude';
import { type AxisSelectState, createAxisSelect } from '../axis-select';
import { type CourseState, createCourse } from '../course';
import type { MagneticModel } from '../declination';
import type { EngineSettings } from '../engine-settings';
import { type EngineState, createEngineState } from '../engine-state';
import { type DirectionSpread, type GravityState, createDirectionSpread, createGravity } from '../gravity';
import { type HeadingFilterState, createHeadingFilter } from '../heading-filter';
import { type FieldReading, type InterferenceState, createFieldReading, createInterference } from '../interference';
import { type FieldFusionSettings, defaultFieldFusionSettings } from '../paths/field-fused';
import { type PlatformFusionSettings, type PlatformPathState, createPlatformPath } from '../paths/platform';
import { type TiltCompassState, createTiltCompassPath } from '../paths/tilt-compass';
import { type PlatformJudgeState, createPlatformJudge } from '../platform-judge';
import { type FrozenCheck, type ReadingCheckSettings, createFrozenCheck, defaultReadingCheckSettings } from '../reading-check';
import { type RewindState, createRewind } from '../rewind';
import { type StillnessState, createStillness } from '../stillness';
import { type TiltResult, type TiltSettings, createTiltResult, defaultTiltSettings, tiltHeadingEuler, tiltHeadingVector } from '../tilt';
import { type AttitudeInputSettings, defaultAttitudeInputSettings } from './attitude-inputs';
import { type CalibrationFeed, createCalibrationFeed } from './calibration-feed';
import { type HeadingCorrection, createHeadingCorrection } from './heading-correction';
import { type LocalFieldSettings, defaultLocalFieldSettings } from './local-field';
import { type ReadingClocks, createReadingClocks } from './reading-clocks';
import { type Refusals, createRefusals } from './refusals';
import { type ReferenceHeading, createReferenceHeading } from './reference-heading';
import { type TrueNorth, createTrueNorth } from './true-north';

/** Reused vectors: a reading's calibrated field, the attitude's up and north, a quaternion, a tilt residual. */
export interface Scratch {
  readonly magUt: Float64Array;
  readonly upDevice: Float64Array;
  readonly northDevice: Float64Array;
  readonly quat: Float64Array;
  readonly tiltResidual: Float64Array;
}

export interface EngineParts {
  readonly settings: Readonly<EngineSettings>;
  readonly state: EngineState;
  readonly model: MagneticModel | null;
  readonly readings: Readonly<ReadingCheckSettings>;
  readonly clocks: ReadingClocks;
  readonly frozen: FrozenCheck;
  readonly refusals: Refusals;
  readonly gravity: GravityState;
  /** The accelerometer's direction scatter about its own mean, world frame (how far it is believed in the fusion). */
  readonly accelSpread: DirectionSpread;
  readonly stillness: StillnessState;
  readonly tiltSettings: Readonly<TiltSettings>;
  readonly tiltFn: typeof tiltHeadingVector;
  /** The field's tilt-compensated heading (tilt compass, and the field measured against the attitude). */
  readonly tilt: TiltResult;
  /** The fused attitude's heading of the reference direction. */
  readonly fusedTilt: TiltResult;
  readonly axisSelect: AxisSelectState;
  readonly filter: HeadingFilterState;
  readonly reference: ReferenceHeading;
  readonly attitude: AttitudeState;
  readonly attitudeInputs: Readonly<AttitudeInputSettings>;
  readonly innovation: HeadingInnovation;
  readonly rewind: RewindState;
  readonly correction: HeadingCorrection;
  readonly interference: InterferenceState;
  readonly fieldReading: FieldReading;
  readonly localField: Readonly<LocalFieldSettings>;
  readonly fieldFusion: Readonly<FieldFusionSettings>;
  readonly tiltCompass: TiltCompassState;
  readonly platformJudge: PlatformJudgeState;
  readonly platform: PlatformPathState;
  readonly accuracy: AccuracyState;
  readonly accuracyIn: AccuracyInputs;
  readonly feed: CalibrationFeed;
  readonly course: CourseState;
  readonly trueNorth: TrueNorth;
  readonly scratch: Scratch;
}

export function createEngineParts(settings: Readonly<EngineSettings>, model: MagneticModel | null): EngineParts {
  const attitude = createAttitude(settings.attitude);
  const axisSelect = createAxisSelect(settings.axisMode, settings.axis);
  const state = createEngineState();
  state.axis = axisSelect.axis;
  return {
    settings,
    state,
    model,
    readings: { ...defaultReadingCheckSettings, ...settings.readings },
    clocks: createReadingClocks(settings.ages),
    frozen: createFrozenCheck(),
    refusals: createRefusals(settings.refusals),
    gravity: createGravity(settings.gravity),
    accelSpread: createDirectionSpread(),
    stillness: createStillness(settings.stillness),
    tiltSettings: { ...defaultTiltSettings, ...settings.tilt },
    tiltFn: settings.formulation === 'euler' ? tiltHeadingEuler : tiltHeadingVector,
    tilt: createTiltResult(),
    fusedTilt: createTiltResult(),
    axisSelect,
    filter: createHeadingFilter(settings.filter),
    reference: createReferenceHeading(settings.heading),
    attitude,
    attitudeInputs: { ...defaultAttitudeInputSettings, ...settings.attitudeInputs },
    innovation: createHeadingInnovation(),
    rewind: createRewind(settings.rewind, attitude),
    correction: createHeadingCorrection(settings.heading),
    interference: createInterference(settings.interference, settings.interferenceWithoutGyro),
    fieldReading: createFieldReading(),
    localField: { ...defaultLocalFieldSettings, ...settings.localField },
    fieldFusion: { ...defaultFieldFusionSettings, ...settings.fieldFusion },
    tiltCompass: createTiltCompassPath(settings.tiltCompass),
    platformJudge: createPlatformJudge(settings.platformJudge),
    platform: createPlatformPath(settings.platform),
    accuracy: createAccuracy(settings.accuracy),
    accuracyIn: createAccuracyInputs(),
    feed: createCalibrationFeed(settings.backgroundCalibration, settings.calibrator, settings.calibrationFeed),
    course: createCourse(settings.course),
    trueNorth: createTrueNorth(settings.courseMode),
    scratch: {
      magUt: new Float64Array(3),
      upDevice: new Float64Array(3),
      northDevice: new Float64Array(3),
      quat: new Float64Array(4),
      tiltResidual: new Float64Array(2),
    },
  };
}
