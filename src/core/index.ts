/**
 * The core's public face, the one door into src/core from every other folder (docs/layers.md;
 * tests/architecture/layers.test.ts holds every import to it). Pure TypeScript (no DOM, no Node,
 * no globals), so the same files run in the page's worker and in Node. Named exports only, and
 * only what something outside the core uses: a name nobody imports is a name nobody can break.
 * Tests may still reach a module behind this file to test it on its own.
 */
// The engine, its settings and the state it draws from: the worker, the command, eval/, the bench.
export { CompassEngine } from './engine';
export { type CourseMode, type EngineState, type NoHeadingReason, type SensorSourceId } from './engine-state';
export { type EngineSettings } from './engine-settings';
export { replayTrace } from './replay';
// The rates a trace is replayed at (recorded, or as Chrome delivers them): the command, eval/, the bench.
export { type SensorRates, traceAtRates } from './browser-rates';

// Traces and the magnetic model: the command, eval/, sim/, the worker.
export { type Trace, readTrace, truthAt } from './trace';
export { TRACE_STREAMS, type TraceStreamName } from './trace-shape';
export { ALT_KM_RANGE, DeclinationInputError, type FieldAtPoint, type MagneticModel, createMagneticModel } from './declination';
export { type GeomagnetismJson, type WmmCoefficients, fromGeomagnetismJson, parseCof } from './wmm-coefficients';
export { InputError, escapeForMessage } from './input-error';
export { scanTraceText } from './trace-scan';
export { scanTraceJson } from './trace-json';
export { unitProblems } from './trace-units';
export { parseIsoDateMs } from './iso-date';

// Calibration: the model everywhere, the file format on the page and in the command, the
// solvers in the bench.
export { type MagCalibration, applyCalibration, copyCalibration, createIdentityCalibration } from './calibration/model';
export { Calibrator, toCalibration } from './calibration/calibrator';
export { fit } from './calibration/fit';
export { CalibrationFileError, type CalibrationJson, MAX_CALIBRATION_FILE_BYTES, calibrationFromJson, calibrationToJson } from './calibration/json';

// The tilt compass's parts on their own: eval/'s plain compass and the bench.
export { type Axis, type AxisMode } from './frames';
export { type HeadingFilterKind, createHeadingFilter, updateHeadingFilter } from './heading-filter';
export { createTiltResult, tiltHeadingEuler, tiltHeadingVector } from './tilt';

// Small pure helpers the page, ui/ and nav/ use (the browser side's whole share of the core's
// code; see docs/layers.md).
export { cardinal16, wrap180, wrap360 } from './angles';
export { deviceOrientationQuaternion } from './orientation';
