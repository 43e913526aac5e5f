/**
 * The worker protocol: the only module both sides share. The page imports the worker's
 * types from here, never the worker's code.
 */
import type { EngineState } from '../core/engine';

export const PROTOCOL_VERSION = 1;

/** Reading kinds in a batch. Each reading is 5 numbers: kind, tMs, x, y, z. */
export const enum ReadingKind {
  Magnetometer = 1,
  Accelerometer = 2,
  Gyroscope = 3,
  /** x = screen.orientation.angle */
  Screen = 4,
}
export const READING_STRIDE = 5;

export type ToWorker =
  | { type: 'hello'; version: number }
  /** `readings` holds `count` readings; its buffer is transferred. */
  | { type: 'readings'; readings: Float64Array; count: number }
  | { type: 'position'; latDeg: number; lonDeg: number; altKm: number; epochMs: number }
  | { type: 'manual-declination'; declinationDeg: number | null };

/** What the page draws: small and plain, once per batch; the engine's own fields, plus the model in use. */
export type DrawState = Pick<
  EngineState,
  | 'tMs' | 'headingDeg' | 'magneticHeadingDeg' | 'declinationDeg' | 'declinationSource' | 'axis'
  | 'calibration' | 'accuracyDeg' | 'disturbed' | 'source' | 'fieldUt' | 'noHeadingReason'
> & {
  modelName: string | null;
  modelValidUntil: string | null;
  modelOutOfRange: boolean;
  skippedReadings: number;
};

export type FromWorker =
  | { type: 'ready'; version: number }
  | { type: 'state'; state: DrawState }
  | { type: 'error'; message: string };
