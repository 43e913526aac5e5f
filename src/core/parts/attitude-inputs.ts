/**
 * The accelerometer and the gyroscope as inputs of the fused attitude, whatever measures its
 * heading: the accelerometer corrects the tilt, believed by how it scatters; the gyroscope turns
 * the attitude, reads its own bias while the phone lies still, and turns the drawn heading
 * between heading measurements (Chrome's magnetometer comes at 10 Hz).
 */
import { gyroUpdate, tiltResidual, tiltUpdate, zeroRateUpdate } from '../attitude';
import { shakeTiltRad, updateDirectionSpread } from '../gravity';
import { persistentSigma } from '../measurement-noise';
import { noteGyro, noteTilt } from '../rewind';
import { isStill, noteGyroForStillness } from '../stillness';
import type { EngineParts } from './parts';
import { withinMeasurementGap } from './reading-clocks';
import { fusedHeading } from './reference-heading';
import { refreshTrueHeading } from './true-north';

export interface AttitudeInputSettings {
  /**
   * How much the accelerometer's direction is believed in the fusion, 1σ per reading: at least
   * `floorRad`, `spreadShare` times its scatter about its own mean in the world frame, and
   * `shakeShare` times the tilt the present shaking of |a| can make (the same for every reading of
   * a stretch; see attitude.ts); and as errors that persist for `correlationS` (a step, a swing).
   */
  accelFloorRad: number;
  accelSpreadShare: number;
  accelShakeShare: number;
  accelCorrelationS: number;
  /** When the phone lies still (stillness.ts) its gyroscope reads the bias, with this noise, rad/s. */
  zeroRateSdRadS: number;
}

export const defaultAttitudeInputSettings: Readonly<AttitudeInputSettings> = {
  accelFloorRad: 0.02,
  accelSpreadShare: 2,
  accelShakeShare: 1,
  accelCorrelationS: 0.25,
  zeroRateSdRadS: 0.005,
};

/** An accelerometer reading (already in gravity) as a tilt measurement of the fused attitude, when there is one. */
export function tiltFromAccelerometer(p: EngineParts, tMs: number, x: number, y: number, z: number): void {
  const att = p.attitude,
    r = p.scratch.tiltResidual,
    s = p.attitudeInputs;
  if (!p.settings.gyroFusion || !att.ready || !tiltResidual(att, x, y, z, r)) return;
  // The accelerometer's direction noise: its scatter about its own mean, and the share of g the
  // shaking leaves (whichever is more), stretched for errors that persist over many readings (a
  // step lasts half a second: at 200 Hz that is 100 readings, not 100 independent ones).
  const spread = updateDirectionSpread(p.accelSpread, tMs, r[0], r[1]);
  const dtS = (tMs - p.clocks.accelTMs) / 1000;
  const perReading = Math.max(s.accelFloorRad, s.accelSpreadShare * spread, s.accelShakeShare * shakeTiltRad(p.gravity));
  const sigmaRad = persistentSigma(perReading, s.accelCorrelationS, dtS);
  tiltUpdate(att, tMs, x, y, z, sigmaRad);
  noteTilt(p.rewind, tMs, x, y, z, sigmaRad);
}

/** A gyroscope reading (rad/s, device frame) turning the fused attitude, and the drawn heading with it. */
export function turnWithGyroscope(p: EngineParts, tMs: number, x: number, y: number, z: number): void {
  const att = p.attitude,
    st = p.state;
  gyroUpdate(att, tMs, x, y, z);
  noteGyro(p.rewind, tMs, x, y, z);
  noteGyroForStillness(p.stillness, tMs, x, y, z);
  // Lying still, the gyroscope reads its own bias.
  if (isStill(p.stillness, tMs)) zeroRateUpdate(att, x, y, z, p.attitudeInputs.zeroRateSdRadS);
  if (st.fused && att.ready && st.magneticHeadingDeg !== null && withinMeasurementGap(p.clocks, tMs)) {
    if (fusedHeading(p, tMs)) refreshTrueHeading(p);
  }
}
