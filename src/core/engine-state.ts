/**
 * The engine's settings (with their units and where the numbers come from) and the state it
 * keeps for a host to draw. The worker protocol imports the state's type from here.
 */
import type { AccuracySettings } from './accuracy';
import type { AttitudeSettings } from './attitude';
import type { AxisSelectSettings } from './axis-select';
import type { CalibrationQuality } from './calibration/model';
import type { CalibratorSettings, Refusal } from './calibration/calibrator';
import type { CourseSettings } from './course';
import type { FieldAtPoint } from './declination';
import type { Axis, AxisMode, ScreenAngleDeg } from './frames';
import type { GravitySettings } from './gravity';
import type { HeadingFilterSettings } from './heading-filter';
import type { InterferenceReason, InterferenceSettings } from './interference';
import type { PlatformJudgeSettings } from './platform-judge';
import { type ReadingCheckSettings, type SkipReason, defaultReadingCheckSettings } from './reading-check';
import type { RewindSettings } from './rewind';
import type { StillnessSettings } from './stillness';
import { type TiltSettings, defaultTiltSettings } from './tilt';

export type Formulation = 'vector' | 'euler';
/** Where the heading comes from: the raw field, one of the platform's own compasses, or the GNSS course. */
export type HeadingSource = 'magnetometer' | 'absolute-orientation' | 'deviceorientationabsolute' | 'webkit' | 'gnss' | 'none';
/** The sensor sources a page can start (every heading source but the course and none). */
export type SensorSourceId = Exclude<HeadingSource, 'gnss' | 'none'>;
/** Sources whose attitude the operating system has already fused. */
export type FusedSource = 'absolute-orientation' | 'deviceorientationabsolute';
/** The platform's own headings: what the default browser paths give instead of the raw field. */
export type PlatformSource = FusedSource | 'webkit';
/** `offer`: a reliable GNSS course is reported beside the compass; `vehicle`: it is shown instead. */
export type CourseMode = 'offer' | 'vehicle';

export interface EngineSettings {
  axisMode: AxisMode;
  formulation: Formulation;
  gravity: Partial<GravitySettings>;
  /** An accelerometer reading older than this is too stale to tilt-compensate with, ms. */
  maxGravityAgeMs: number;
  /**
   * Hard-iron error assumed to remain when no calibration has been fitted, µT: the browser's
   * `Magnetometer` is already calibrated by the OS, to about this (Android's hub: ~5 µT bound).
   */
  uncalibratedResidualUt: number;
  filter: Partial<HeadingFilterSettings>;
  tilt: TiltSettings;
  axis: Partial<AxisSelectSettings>;
  readings: ReadingCheckSettings;
  /** Interference gates with the gyroscope fused, and without it (see interference.ts). */
  interference: Partial<InterferenceSettings>;
  interferenceWithoutGyro: Partial<InterferenceSettings>;
  /** Fuse the gyroscope when there is one (`compass replay --no-gyro` leaves it out). */
  gyroFusion: boolean;
  attitude: Partial<AttitudeSettings>;
  /**
   * How much the accelerometer's direction is believed in the fusion, 1σ per reading: at least
   * `floorRad`, `spreadShare` times its scatter about its own mean in the world frame, and
   * `shakeShare` times the tilt the present shaking of |a| can make (the same for every reading of
   * a stretch; see attitude.ts); and as errors that persist for `correlationS` (a step, a swing).
   */
  accelDirection: { floorRad: number; spreadShare: number; shakeShare: number; correlationS: number };
  /**
   * The field's heading noise in the fusion: the magnetometer's own noise (µT, across the
   * horizontal field) and a floor for what the model of it leaves out, degrees, which persists
   * for about `headingNoiseCorrelationS`.
   */
  magnetometerNoiseUt: number;
  headingNoiseFloorDeg: number;
  headingNoiseCorrelationS: number;
  /** How far one field reading's heading may stray beyond its white noise before the innovation gate counts it, 1σ, degrees. */
  innovationGateFloorDeg: number;
  /** When the phone lies still (stillness.ts) its gyroscope reads the bias, with this noise, rad/s. */
  stillness: Partial<StillnessSettings>;
  zeroRateSdRadS: number;
  /** When a disturbance begins, the heading is re-processed from this long before, without the field, s. */
  rewindS: number;
  rewind: Partial<RewindSettings>;
  /** Without a gyroscope a distrusted field holds the heading for at most this long; then it is followed, flagged, s. */
  maxHoldS: number;
  /** ... unless it is bent further than this from the local field (as a heading error): then there is no heading, degrees. */
  maxFollowBendDeg: number;
  /** A heading whose stated accuracy would be wider than this is no heading: nothing is drawn, degrees. */
  maxAccuracyDeg: number;
  /** A gyroscope reading older than this at a magnetometer reading means there is no gyroscope now, ms. */
  maxGyroAgeMs: number;
  /**
   * The platform's own fused attitude (AbsoluteOrientationSensor, DeviceOrientation, iOS's
   * compass) as the measurement the gyroscope fusion corrects itself by, on the default paths:
   * its "up" (1σ, rad, persisting for `tiltCorrelationS`), its heading (1σ at least, degrees,
   * persisting for `headingCorrelationS`; iOS's own accuracy, times `accuracyShare`, where it is
   * more), judged against the gyroscope with `judge` (interference.ts's innovation settings).
   */
  platform: Partial<PlatformFusionSettings>;
  /** Which platform headings are believed, judged against the gyroscope (platform-judge.ts). */
  platformJudge: Partial<PlatformJudgeSettings>;
  courseMode: CourseMode;
  course: Partial<CourseSettings>;
  accuracy: Partial<AccuracySettings>;
  /** Calibrate in the background from the raw readings (`compass replay --no-calibration` turns it off). */
  backgroundCalibration: boolean;
  calibrator: Partial<CalibratorSettings>;
  /** A reading teaches the calibration only within this share of the local field's strength (when both are known). */
  calibrationSampleShare: number;
}

export interface PlatformFusionSettings {
  tiltSdRad: number;
  tiltCorrelationS: number;
  headingNoiseDeg: number;
  headingCorrelationS: number;
  accuracyShare: number;
  /** Whether the gyroscope's bias learns from the platform's heading (else only from stillness and tilt). */
  learnBias: boolean;
  /** How far one platform heading may stray before the gyroscope's judge counts it, 1σ, degrees. */
  gateFloorDeg: number;
  /** Agreement verifies the heading only from this long after the attitude started, s. */
  verifiableAfterS: number;
}

export const defaultPlatformFusionSettings: Readonly<PlatformFusionSettings> = {
  tiltSdRad: 0.02,
  tiltCorrelationS: 0.5,
  headingNoiseDeg: 2,
  headingCorrelationS: 2,
  accuracyShare: 0.5,
  learnBias: false,
  gateFloorDeg: 8,
  verifiableAfterS: 2,
};

export const defaultEngineSettings: Readonly<EngineSettings> = {
  axisMode: 'auto',
  formulation: 'vector',
  gravity: {},
  maxGravityAgeMs: 1000,
  uncalibratedResidualUt: 2,
  filter: {},
  tilt: defaultTiltSettings,
  axis: {},
  readings: defaultReadingCheckSettings,
  interference: {},
  interferenceWithoutGyro: {},
  gyroFusion: true,
  attitude: {},
  accelDirection: { floorRad: 0.02, spreadShare: 2, shakeShare: 1, correlationS: 0.25 },
  magnetometerNoiseUt: 1,
  headingNoiseFloorDeg: 2,
  headingNoiseCorrelationS: 2,
  innovationGateFloorDeg: 8,
  stillness: {},
  zeroRateSdRadS: 0.005,
  rewindS: 2,
  rewind: {},
  maxHoldS: 3,
  maxFollowBendDeg: 60,
  maxAccuracyDeg: 90,
  maxGyroAgeMs: 250,
  platform: {},
  platformJudge: {},
  courseMode: 'offer',
  course: {},
  accuracy: {},
  backgroundCalibration: true,
  calibrator: {},
  calibrationSampleShare: 0.1,
};

export interface SkipCounts {
  magnetometer: number;
  accelerometer: number;
  gyroscope: number;
  screen: number;
  position: number;
  /** Fused attitudes and compass headings from the operating system. */
  orientation: number;
}

export type NoHeadingReason =
  | 'no-magnetometer' | 'no-accelerometer' | 'stale-accelerometer' | 'vertical-axis' | 'field-parallel-to-gravity'
  /** iOS says its own compass is not calibrated (webkitCompassAccuracy < 0). */
  | 'os-uncalibrated'
  /** The magnetometer repeats one value exactly: it has stopped measuring. */
  | 'frozen-magnetometer'
  /**
   * The field is disturbed and nothing says where north is: it has not been the Earth's since
   * the compass started, or (without a gyroscope) it is bent too far to follow after the hold.
   */
  | 'disturbed-field';

/** What a host draws. One object, reused: copy what you keep. */
export interface EngineState {
  /** Time of the latest reading used, ms on the sensors' clock. */
  tMs: number;
  /** True heading, [0, 360), null until there is one or while no declination is known. */
  headingDeg: number | null;
  /** Magnetic heading, [0, 360), null until there is one. */
  magneticHeadingDeg: number | null;
  /** Declination in use, degrees east positive, or null (unknown). */
  declinationDeg: number | null;
  /** Where the declination came from. */
  declinationSource: 'wmm' | 'manual' | 'none';
  /** The WMM answer at the position, when there is one. */
  field: FieldAtPoint | null;
  axis: Axis;
  calibration: CalibrationQuality;
  /** Bumped each time the calibration in use changes (a new fit, or one set from outside). */
  calibrationVersion: number;
  /** The background calibration's samples and their orientation coverage, [0, 1]. */
  calibrationSamples: number;
  calibrationCoverage: number;
  /** Why the last background fit was refused, or null. */
  calibrationRefusal: Refusal['reason'] | null;
  /** Whether the heading comes from the gyroscope-fused attitude (else from the tilt compass alone). */
  fused: boolean;
  /** Estimated error of `headingDeg` (the true error stays within it two times in three), degrees; null when there is no heading. */
  accuracyDeg: number | null;
  /** The field is not trusted now (see interference.ts): carried by the gyroscope, held, or followed and flagged. */
  disturbed: boolean;
  disturbedReason: InterferenceReason;
  source: HeadingSource;
  /** Measured |B| after calibration, µT. */
  fieldUt: number;
  /** Measured dip of the field below the horizontal, degrees. */
  dipDeg: number;
  /** The local field the judge has learned (NaN until it has), µT and degrees. */
  localFieldUt: number;
  localDipDeg: number;
  /** Screen normal from up, degrees (0 flat screen up, 90 upright). */
  tiltDeg: number;
  /** Up (unit vector, device frame) as the heading last used it: x and y, for a level on the page. */
  upDeviceX: number;
  upDeviceY: number;
  screenAngleDeg: ScreenAngleDeg;
  /** Readings skipped, per stream. */
  skipped: SkipCounts;
  /** Readings used but not trusted: accelerometer readings in free fall or under strong acceleration. */
  discounted: { accelerometer: number };
  /** Times a stream's clock jumped back by more than `clockResetMs` and was started again. */
  clockResets: number;
  /** Times the heading was re-processed without the field at the start of a disturbance. */
  rewinds: number;
  lastSkip: { stream: keyof SkipCounts; reason: SkipReason } | null;
  /** The reliable GNSS course (true north), when moving fast enough, else null. */
  gnssCourseDeg: number | null;
  gnssSpeedMps: number | null;
  /** The compass's true heading minus the GNSS course, degrees (−180, 180], when both exist. */
  courseDifferenceDeg: number | null;
  /** Why there is no heading right now, or null when there is one. */
  noHeadingReason: NoHeadingReason | null;
}

export function createEngineState(): EngineState {
  return {
    tMs: 0,
    headingDeg: null,
    magneticHeadingDeg: null,
    declinationDeg: null,
    declinationSource: 'none',
    field: null,
    axis: 'screen-up',
    calibration: 'none',
    calibrationVersion: 0,
    calibrationSamples: 0,
    calibrationCoverage: 0,
    calibrationRefusal: null,
    fused: false,
    accuracyDeg: null,
    disturbed: false,
    disturbedReason: null,
    source: 'none',
    fieldUt: 0,
    dipDeg: 0,
    localFieldUt: NaN,
    localDipDeg: NaN,
    tiltDeg: 0,
    upDeviceX: 0,
    upDeviceY: 0,
    screenAngleDeg: 0,
    skipped: { magnetometer: 0, accelerometer: 0, gyroscope: 0, screen: 0, position: 0, orientation: 0 },
    discounted: { accelerometer: 0 },
    clockResets: 0,
    rewinds: 0,
    lastSkip: null,
    gnssCourseDeg: null,
    gnssSpeedMps: null,
    courseDifferenceDeg: null,
    noHeadingReason: 'no-magnetometer',
  };
}
