/**
 * The core's public face: what the worker, the command, the bench and the evaluation use. Pure
 * TypeScript (no DOM, no Node, no globals), so the same files run in the page's worker and in
 * Node. The modules behind it each hold one concept (see the README's layer picture); reach past
 * this file only to test a module on its own.
 */
export { CompassEngine, G } from './engine';
export * from './engine-state';
export { replayTrace, type ReplayOptions } from './replay';
export { MAX_TRACE_ROWS, type Trace, TraceError, type TraceStream, readTrace, traceToJson, truthAt } from './trace';
export { ALT_KM_RANGE, DeclinationInputError, type FieldAtPoint, type MagneticModel, createMagneticModel } from './declination';
export { type GeomagnetismJson, type WmmCoefficients, WmmParseError, fromGeomagnetismJson, parseCof } from './wmm-coefficients';
export { InputError } from './input-error';
export { parseIsoDateMs } from './iso-date';
export { type CalibrationQuality, type MagCalibration, applyCalibration, copyCalibration, createIdentityCalibration } from './calibration/model';
export { Calibrator, type Fitted, toCalibration } from './calibration/calibrator';
export { fit } from './calibration/fit';
export { CalibrationFileError, type CalibrationJson, MAX_CALIBRATION_FILE_BYTES, calibrationFromJson, calibrationToJson } from './calibration/json';
export { type Axis, type AxisMode } from './frames';
export { type HeadingFilterKind, createHeadingFilter, updateHeadingFilter } from './heading-filter';
export { createTiltResult, tiltHeadingEuler, tiltHeadingVector } from './tilt';
export { angleDiffDeg, cardinal16, wrap180, wrap360 } from './angles';
