/** The worker's logic as a pure reducer, so vitest can drive it without a Worker. */
import { CompassEngine, type MagneticModel, copyCalibration } from '../core';
import { type DrawState, type FromWorker, PROTOCOL_VERSION, READING_STRIDE, ReadingKind, type ToWorker } from '../protocol/messages';

export interface WorkerState {
  engine: CompassEngine;
  /** The calibration version the page already knows. */
  announcedVersion: number;
  /** The epoch of the page's last calibration message, sent back with each fit found from it. */
  calibrationEpoch: number;
  guided: boolean;
  bins: Uint8Array;
}

export function createWorkerState(model: MagneticModel): WorkerState {
  const engine = new CompassEngine({}, model);
  return {
    engine,
    announcedVersion: engine.state.calibrationVersion,
    calibrationEpoch: 0,
    guided: false,
    bins: new Uint8Array(engine.calibrator?.buffer.bins ?? 0),
  };
}

/** Events to send after a message: a calibration the background found, for the page to store. */
export function events(ws: WorkerState): FromWorker[] {
  const e = ws.engine;
  if (e.state.calibrationVersion === ws.announcedVersion) return [];
  ws.announcedVersion = e.state.calibrationVersion;
  if (e.calibration.quality === 'none') return [];
  const c = e.calibration;
  return [{ type: 'calibration', calibration: copyCalibration(c), epoch: ws.calibrationEpoch }];
}

export function drawState(ws: WorkerState): DrawState {
  const s = ws.engine.state;
  const sk = s.diagnostics.skipped;
  return {
    tMs: s.tMs,
    headingDeg: s.headingDeg,
    magneticHeadingDeg: s.magneticHeadingDeg,
    declinationDeg: s.declinationDeg,
    declinationSource: s.declinationSource,
    modelName: s.field?.model ?? null,
    modelValidUntil: s.field?.validUntil ?? null,
    modelOutOfRange: s.field?.outOfRange ?? false,
    axis: s.axis,
    calibration: s.calibration,
    accuracyDeg: s.accuracyDeg,
    disturbed: s.disturbed,
    source: s.source,
    fieldUt: s.fieldUt,
    tiltDeg: s.tiltDeg,
    upDeviceX: s.upDeviceX,
    upDeviceY: s.upDeviceY,
    screenAngleDeg: s.screenAngleDeg,
    dipDeg: s.dipDeg,
    localFieldUt: s.localFieldUt,
    localDipDeg: s.localDipDeg,
    disturbedReason: s.disturbedReason,
    gnssCourseDeg: s.gnssCourseDeg,
    gnssSpeedMps: s.gnssSpeedMps,
    courseDifferenceDeg: s.courseDifferenceDeg,
    fused: s.fused,
    expectedFieldUt: s.field ? s.field.totalIntensityUt : null,
    noHeadingReason: s.noHeadingReason,
    skippedReadings: sk.magnetometer + sk.accelerometer + sk.gyroscope + sk.screen + sk.position + sk.orientation,
    calibrationSamples: s.calibrationSamples,
    calibrationCoverage: s.calibrationCoverage,
    calibrationRefusal: s.calibrationRefusal,
    calibrationFitErrorPercent: ws.engine.calibration.quality === 'none' ? null : ws.engine.calibration.fitErrorPercent,
    calibrationSolver: ws.engine.calibration.solver,
    coverageBins: ws.guided && ws.engine.calibrator ? Array.from(ws.engine.calibrator.buffer.binCounts(ws.bins)) : null,
    coverageBands: ws.engine.calibrator?.buffer.settings.bands ?? 0,
    coverageSectors: ws.engine.calibrator?.buffer.settings.sectors ?? 0,
  };
}

/** Handles one message; returns the reply, if any. Never throws on a reading. */
export function handle(ws: WorkerState, msg: ToWorker): FromWorker | null {
  const e = ws.engine;
  switch (msg.type) {
    case 'hello':
      return msg.version === PROTOCOL_VERSION
        ? { type: 'ready', version: PROTOCOL_VERSION }
        : { type: 'error', message: `protocol ${msg.version} != worker's ${PROTOCOL_VERSION}: reload the page` };
    case 'readings': {
      const r = msg.readings;
      const n = Math.min(msg.count, Math.floor(r.length / READING_STRIDE));
      for (let i = 0; i < n; i++) {
        const o = i * READING_STRIDE;
        switch (r[o]) {
          case ReadingKind.Magnetometer:
            e.magnetometer(r[o + 1], r[o + 2], r[o + 3], r[o + 4]);
            break;
          case ReadingKind.Accelerometer:
            e.accelerometer(r[o + 1], r[o + 2], r[o + 3], r[o + 4]);
            break;
          case ReadingKind.Gyroscope:
            e.gyroscope(r[o + 1], r[o + 2], r[o + 3], r[o + 4]);
            break;
          case ReadingKind.Screen:
            e.screen(r[o + 1], r[o + 2]);
            break;
          case ReadingKind.AbsoluteOrientation:
            e.orientationQuaternion(r[o + 1], r[o + 2], r[o + 3], r[o + 4], r[o + 5], 'absolute-orientation');
            break;
          case ReadingKind.DeviceOrientationAbsolute:
            e.orientationAngles(r[o + 1], r[o + 2], r[o + 3], r[o + 4]);
            break;
          case ReadingKind.WebkitCompass:
            e.compassHeading(r[o + 1], r[o + 2], r[o + 3], r[o + 4], r[o + 5]);
            break;
          case ReadingKind.Course:
            e.course(r[o + 1], r[o + 2], r[o + 3]);
            break;
          default:
            break;
        }
      }
      return { type: 'state', state: drawState(ws) };
    }
    case 'position':
      e.position(msg.latDeg, msg.lonDeg, msg.altKm, msg.epochMs);
      return { type: 'state', state: drawState(ws) };
    case 'calibration':
      if (msg.calibration) e.setCalibration(msg.calibration);
      else e.resetCalibration();
      ws.calibrationEpoch = Number.isFinite(msg.epoch) ? msg.epoch : 0;
      ws.announcedVersion = e.state.calibrationVersion; // the page knows this one
      return { type: 'state', state: drawState(ws) };
    case 'course-mode':
      e.setCourseMode(msg.mode === 'vehicle' ? 'vehicle' : 'offer');
      return { type: 'state', state: drawState(ws) };
    case 'guided':
      ws.guided = msg.on;
      return { type: 'state', state: drawState(ws) };
    case 'manual-declination':
      e.setManualDeclination(msg.declinationDeg);
      return { type: 'state', state: drawState(ws) };
    default: {
      const never: never = msg;
      void never;
      return null;
    }
  }
}
