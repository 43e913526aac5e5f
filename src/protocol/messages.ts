/**
 * The worker protocol: the only module both sides share. The page imports the worker's
 * types from here, never the worker's code.
 */
import type { CourseMode, EngineState, MagCalibration, SensorSourceId } from '../core';

/** The facts both sides share, from their one home. */
export type { CourseMode, SensorSourceId };

export const PROTOCOL_VERSION = 4;

/**
 * Reading kinds in a batch. Each reading is 6 numbers: kind, tMs, then up to four values
 * (unused ones 0). Times are ms on the page's clock (performance.now(); sensor timestamps
 * share it). Vectors are in the device frame.
 */
export const enum ReadingKind {
  /** µT: x, y, z */
  Magnetometer = 1,
  /** m/s², gravity included: x, y, z */
  Accelerometer = 2,
  /** rad/s: x, y, z */
  Gyroscope = 3,
  /** screen.orientation.angle */
  Screen = 4,
  /** AbsoluteOrientationSensor, device → ENU (magnetic north): qx, qy, qz, qw */
  AbsoluteOrientation = 5,
  /** deviceorientationabsolute, degrees: alpha, beta, gamma */
  DeviceOrientationAbsolute = 6,
  /** iOS, degrees: webkitCompassHeading, webkitCompassAccuracy, and the event's beta and gamma (its tilt) */
  WebkitCompass = 7,
  /** GNSS velocity: coords.speed (m/s), coords.heading (degrees from true north); NaN when unknown */
  Course = 8,
}
export const READING_STRIDE = 6;

export type ToWorker =
  | { type: 'hello'; version: number }
  /** `readings` holds `count` readings; its buffer is transferred. */
  | { type: 'readings'; readings: Float64Array; count: number }
  | { type: 'position'; latDeg: number; lonDeg: number; altKm: number; epochMs: number }
  | { type: 'manual-declination'; declinationDeg: number | null }
  /**
   * The calibration to use (kept by the page across worker restarts); null: forget it and start
   * afresh. `epoch` counts the page's choices (stored, imported, reset), so a fit the worker found
   * before the latest one, still on its way, is known as stale.
   */
  | { type: 'calibration'; calibration: MagCalibration | null; epoch: number }
  /** While the guided calibration screen is open, states carry the orientation bins. */
  | { type: 'guided'; on: boolean }
  /** Whether a reliable GNSS course replaces the compass (a vehicle) or is only offered. */
  | { type: 'course-mode'; mode: CourseMode };

/** What the page draws: small and plain, once per batch; the engine's own fields, plus the model in use. */
export type DrawState = Pick<
  EngineState,
  | 'tMs'
  | 'headingDeg'
  | 'magneticHeadingDeg'
  | 'declinationDeg'
  | 'declinationSource'
  | 'axis'
  | 'calibration'
  | 'accuracyDeg'
  | 'disturbed'
  | 'disturbedReason'
  | 'source'
  | 'fieldUt'
  | 'dipDeg'
  | 'localFieldUt'
  | 'localDipDeg'
  | 'tiltDeg'
  | 'upDeviceX'
  | 'upDeviceY'
  | 'screenAngleDeg'
  | 'fused'
  | 'noHeadingReason'
  | 'gnssCourseDeg'
  | 'gnssSpeedMps'
  | 'courseDifferenceDeg'
> & {
  modelName: string | null;
  modelValidUntil: string | null;
  modelOutOfRange: boolean;
  skippedReadings: number;
  calibrationSamples: number;
  calibrationCoverage: number;
  calibrationRefusal: string | null;
  calibrationFitErrorPercent: number | null;
  calibrationSolver: number;
  /** Samples per orientation bin (bands × sectors, band 0 = field towards −z), only while guided. */
  coverageBins: number[] | null;
  coverageBands: number;
  coverageSectors: number;
  /** The WMM's total intensity at the position, µT, or null. */
  expectedFieldUt: number | null;
};

export type FromWorker =
  | { type: 'ready'; version: number }
  | { type: 'state'; state: DrawState }
  /** The background calibration found a better fit: the page stores it (unless `epoch`, the page's choice it built on, is an old one). */
  | { type: 'calibration'; calibration: MagCalibration; epoch: number }
  | { type: 'error'; message: string };
