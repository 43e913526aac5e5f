/**
 * The state the engine keeps for a host to draw, and the names of its sources. The worker
 * protocol imports the state's type from here; the settings are in engine-settings.ts.
 */
import type { CalibrationQuality } from './calibration/model';
import type { Refusal } from './calibration/calibrator';
import type { FieldAtPoint } from './declination';
import type { Axis, ScreenAngleDeg } from './frames';
import type { InterferenceReason } from './interference';
import type { SkipReason } from './reading-check';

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
  | 'no-magnetometer'
  | 'no-accelerometer'
  | 'stale-accelerometer'
  | 'vertical-axis'
  | 'field-parallel-to-gravity'
  /** iOS says its own compass is not calibrated (webkitCompassAccuracy < 0). */
  | 'os-uncalibrated'
  /** The magnetometer repeats one value exactly: it has stopped measuring. */
  | 'frozen-magnetometer'
  /**
   * The field is disturbed and nothing says where north is: it has not been the Earth's since
   * the compass started, or (without a gyroscope) it is bent too far to follow after the hold.
   */
  | 'disturbed-field'
  /** The magnetometer has been reading more than it can (saturated), for half a second or five readings. */
  | 'saturated-magnetometer'
  /** The magnetometer has been reading exact zeros. */
  | 'zero-magnetometer'
  /** The magnetometer has been sending values that are not numbers (NaN, Infinity). */
  | 'magnetometer-not-a-number'
  /** The magnetometer's timestamps have been running backwards. */
  | 'time-backwards'
  /** The magnetometer reads about 1000× (nT) or 1/100 (gauss) of the Earth's field: not in µT. */
  | 'likely-unit-error'
  /** The accelerometer reads about 1/9.81 of gravity: in g, not m/s². */
  | 'accelerometer-unit-error';

/** The engine's own counters (the command's stderr, the page's developer report, the tests). */
export interface EngineDiagnostics {
  /** Readings skipped, per stream. */
  skipped: SkipCounts;
  /** Readings used but not trusted: accelerometer readings in free fall or under strong acceleration. */
  discounted: { accelerometer: number };
  /** Times a stream's clock jumped back by more than `clockResetMs` and was started again. */
  clockResets: number;
  /** Times the heading was re-processed without the field at the start of a disturbance. */
  rewinds: number;
  /** The last reading skipped: its stream and why (one object, reused). */
  lastSkip: { stream: keyof SkipCounts; reason: SkipReason } | null;
}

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
  /** What the engine refused, discounted and restarted: counters for a developer, not for drawing. */
  diagnostics: EngineDiagnostics;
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
    diagnostics: {
      skipped: { magnetometer: 0, accelerometer: 0, gyroscope: 0, screen: 0, position: 0, orientation: 0 },
      discounted: { accelerometer: 0 },
      clockResets: 0,
      rewinds: 0,
      lastSkip: null,
    },
    gnssCourseDeg: null,
    gnssSpeedMps: null,
    courseDifferenceDeg: null,
    noHeadingReason: 'no-magnetometer',
  };
}
