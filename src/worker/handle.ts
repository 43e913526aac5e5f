/** The worker's logic as a pure reducer, so vitest can drive it without a Worker. */
import { createIdentityCalibration } from '../core/calibration/model';
import { CompassEngine } from '../core/engine';
import type { MagneticModel } from '../core/declination';
import { type DrawState, type FromWorker, PROTOCOL_VERSION, READING_STRIDE, ReadingKind, type ToWorker } from '../protocol/messages';

export interface WorkerState {
  engine: CompassEngine;
}

export function createWorkerState(model: MagneticModel): WorkerState {
  return { engine: new CompassEngine({}, model) };
}

export function drawState(ws: WorkerState): DrawState {
  const s = ws.engine.state;
  const sk = s.skipped;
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
    noHeadingReason: s.noHeadingReason,
    skippedReadings: sk.magnetometer + sk.accelerometer + sk.gyroscope + sk.screen + sk.position + sk.orientation,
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
          case ReadingKind.Magnetometer: e.magnetometer(r[o + 1], r[o + 2], r[o + 3], r[o + 4]); break;
          case ReadingKind.Accelerometer: e.accelerometer(r[o + 1], r[o + 2], r[o + 3], r[o + 4]); break;
          case ReadingKind.Gyroscope: e.gyroscope(r[o + 1], r[o + 2], r[o + 3], r[o + 4]); break;
          case ReadingKind.Screen: e.screen(r[o + 1], r[o + 2]); break;
          case ReadingKind.AbsoluteOrientation: e.orientationQuaternion(r[o + 1], r[o + 2], r[o + 3], r[o + 4], r[o + 5], 'absolute-orientation'); break;
          case ReadingKind.DeviceOrientationAbsolute: e.orientationAngles(r[o + 1], r[o + 2], r[o + 3], r[o + 4]); break;
          case ReadingKind.WebkitCompass: e.compassHeading(r[o + 1], r[o + 2], r[o + 3]); break;
          default: break;
        }
      }
      return { type: 'state', state: drawState(ws) };
    }
    case 'position':
      e.position(msg.latDeg, msg.lonDeg, msg.altKm, msg.epochMs);
      return { type: 'state', state: drawState(ws) };
    case 'calibration':
      e.setCalibration(msg.calibration ?? createIdentityCalibration());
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
