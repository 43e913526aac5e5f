/**
 * Driving the engine's parts (src/core/parts/parts.ts) directly, for the unit tests of each part
 * and path: the parts made from settings merged as the engine merges them, and a reading of each
 * stream handed to its part the way the composer hands it (without the edge checks: the
 * scenarios here are clean, and the edge has its own tests). The truths the tests compare
 * against come from src/sim/scenario.ts and NOAA's model, never from here.
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { applyCalibration } from '../../src/core/calibration/model';
import { type MagneticModel, createMagneticModel } from '../../src/core/declination';
import { type EngineSettings, defaultEngineSettings } from '../../src/core/engine-settings';
import { updateGravity } from '../../src/core/gravity';
import { tiltFromAccelerometer, turnWithGyroscope } from '../../src/core/parts/attitude-inputs';
import { feedCalibration, keepFromCalibration } from '../../src/core/parts/calibration-feed';
import { useGyroAttitude } from '../../src/core/parts/heading-correction';
import { type EngineParts, createEngineParts } from '../../src/core/parts/parts';
import { refreshTrueHeading } from '../../src/core/parts/true-north';
import { fieldFusedHeading, fieldFusionReady } from '../../src/core/paths/field-fused';
import { tiltCompassHeading } from '../../src/core/paths/tilt-compass';
import { noteAccelForStillness } from '../../src/core/stillness';
import { parseCof } from '../../src/core/wmm-coefficients';
import type { V3 } from '../../src/sim/scenario';

/** The parts of an engine with these settings over the defaults (as `new CompassEngine(settings)` merges them). */
export function partsWith(settings: Partial<EngineSettings> = {}, model: MagneticModel | null = null): EngineParts {
  return createEngineParts({ ...defaultEngineSettings, ...settings }, model);
}

let wmm: MagneticModel | null = null;
/** NOAA's WMM2025, from the coefficient file the app ships. */
export function wmm2025(): MagneticModel {
  wmm ??= createMagneticModel([parseCof(readFileSync(fileURLToPath(new URL('../../wmm/WMM2025.COF', import.meta.url)), 'utf8'))]);
  return wmm;
}

/** An accelerometer reading (m/s², device frame) into gravity, stillness and the fused attitude's tilt. */
export function feedAccel(p: EngineParts, tMs: number, a: Readonly<V3>): void {
  updateGravity(p.gravity, tMs, a[0], a[1], a[2]);
  noteAccelForStillness(p.stillness, tMs, a[0], a[1], a[2]);
  tiltFromAccelerometer(p, tMs, a[0], a[1], a[2]);
  p.clocks.accelTMs = tMs;
}

/** A gyroscope reading (rad/s, device frame) turning the fused attitude. */
export function feedGyro(p: EngineParts, tMs: number, w: Readonly<V3>): void {
  p.clocks.gyroTMs = tMs;
  if (p.settings.gyroFusion) turnWithGyroscope(p, tMs, w[0], w[1], w[2]);
}

/** A raw magnetometer reading (µT, device frame), calibrated into the scratch vector the paths take. */
export function calibratedField(p: EngineParts, tMs: number, rawUt: Readonly<V3>): Float64Array {
  const m = p.scratch.magUt;
  p.clocks.magTMs = tMs;
  p.state.tMs = tMs;
  m[0] = rawUt[0];
  m[1] = rawUt[1];
  m[2] = rawUt[2];
  return applyCalibration(m, m, p.feed.calibration);
}

/**
 * A raw magnetometer reading through the path the composer would choose (the gyroscope-fused
 * one while the gyroscope reads and gravity has caught up, else the tilt compass), the
 * calibration fed as it feeds it, and the true heading; whether it gave a heading.
 */
export function feedField(p: EngineParts, tMs: number, rawUt: Readonly<V3>): boolean {
  const m = calibratedField(p, tMs, rawUt);
  const ok = useGyroAttitude(p, tMs, 'magnetometer') && fieldFusionReady(p) ? fieldFusedHeading(p, tMs, m) : tiltCompassHeading(p, tMs, m);
  if (!keepFromCalibration(p, tMs)) feedCalibration(p, tMs, rawUt[0], rawUt[1], rawUt[2]);
  if (ok) refreshTrueHeading(p);
  return ok;
}
