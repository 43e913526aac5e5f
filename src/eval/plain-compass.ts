/**
 * The floor every walk must beat: a plain tilt-compensated compass, as the tyrex set's README
 * defines it. The field through the paired calibration, the mean of the last 6 accelerometer
 * readings as "up", the vector tilt compensation, and nothing else: no gyroscope, no filter, no
 * gates. One heading per magnetometer reading, on a fixed axis, true north by the declination.
 *
 * It reuses the engine's tilt function (tested against AN4248's Euler form in
 * tests/core/tilt.test.ts) and the calibration model, so the comparison measures what the engine
 * adds on top of them, nothing else.
 */
import { applyCalibration, type MagCalibration, type Axis, createTiltResult, tiltHeadingVector, type Trace } from '../core';

export interface PlainRow {
  tMs: number;
  headingDeg: number | null;
}

const ACCEL_MEAN_READINGS = 6;

export function plainCompassRows(trace: Trace, calibration: MagCalibration | null, axis: Axis, declinationDeg: number): PlainRow[] {
  const acc = trace.accelerometer,
    mag = trace.magnetometer;
  const window = new Float64Array(ACCEL_MEAN_READINGS * 3);
  const up = new Float64Array(3),
    m = new Float64Array(3);
  const tilt = createTiltResult();
  const rows: PlainRow[] = [];
  let ai = 0,
    filled = 0;
  for (let i = 0; i < mag.rows; i++) {
    const o = i * mag.width;
    const tMs = mag.values[o];
    // Every accelerometer reading up to this magnetometer reading's time.
    while (ai < acc.rows && acc.values[ai * acc.width] <= tMs) {
      const k = (filled % ACCEL_MEAN_READINGS) * 3,
        a = ai * acc.width;
      window[k] = acc.values[a + 1];
      window[k + 1] = acc.values[a + 2];
      window[k + 2] = acc.values[a + 3];
      filled++;
      ai++;
    }
    if (filled === 0) {
      rows.push({ tMs, headingDeg: null });
      continue;
    }
    const count = Math.min(filled, ACCEL_MEAN_READINGS);
    up[0] = up[1] = up[2] = 0;
    for (let k = 0; k < count; k++) {
      up[0] += window[3 * k];
      up[1] += window[3 * k + 1];
      up[2] += window[3 * k + 2];
    }
    m[0] = mag.values[o + 1];
    m[1] = mag.values[o + 2];
    m[2] = mag.values[o + 3];
    if (calibration) applyCalibration(m, m, calibration);
    tiltHeadingVector(tilt, m, up, axis, 0);
    rows.push({ tMs, headingDeg: tilt.valid ? (((tilt.headingDeg + declinationDeg) % 360) + 360) % 360 : null });
  }
  return rows;
}
