/**
 * A long soak in Node: an hour of a hand-held phone (10 Hz magnetometer, 50 Hz accelerometer and
 * gyroscope with the residual bias of an OS-compensated one, ~0.05°/s, and noise), no gyroscope
 * while it tumbles, a 40 µT hard iron that background calibration must find from a
 * tumble every 10 minutes, a magnet held near for 20 s every 7 minutes, and the worker
 * restarted every 15 minutes with the context the page keeps (position, calibration). Memory
 * must stay bounded and the heading error must not drift.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import type { MagCalibration } from '../../src/core/calibration/model';
import { nodeMagneticModel } from '../../src/node/node-model';
import { attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../../src/sim/scenario';

const MINUTES = Number(process.env.SOAK_MINUTES ?? 60);

describe('soak', () => {
  it(`${MINUTES} minutes with calibration, interference and worker restarts: bounded memory, no drift`, () => {
    const model = nodeMagneticModel();
    const when = Date.UTC(2026, 5, 1);
    const f = model.fieldAt(60.17, 24.94, 0, when);
    const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
    const hardIron = [32, -18, 15];
    const r = rng(11);
    const newEngine = (cal: MagCalibration | null) => {
      const e = new CompassEngine({}, model);
      e.position(60.17, 24.94, 0, when);
      if (cal) e.setCalibration(cal);
      return e;
    };
    let engine = newEngine(null);
    let stored: MagCalibration | null = null;
    let lastVersion = 0;
    let yaw = 0,
      yawRate = 0;
    const rad = Math.PI / 180;
    const errs: number[][] = Array.from({ length: Math.ceil(MINUTES / 10) }, () => []);
    const heap: number[] = [];
    let restarts = 0,
      disturbedReadings = 0,
      readingsFed = 0;
    const totalMs = MINUTES * 60_000;
    for (let tMs = 0; tMs < totalMs; tMs += 20) {
      const minute = tMs / 60_000;
      const tumbling = minute % 10 < 0.5; // the first 30 s of every 10 minutes
      const magnet = minute % 7 > 3 && minute % 7 < 3 + 20 / 60;
      // Worker restart every 15 minutes: a new engine from what the page kept.
      if (tMs > 0 && tMs % (15 * 60_000) === 0) {
        engine = newEngine(stored);
        lastVersion = engine.state.calibrationVersion;
        restarts++;
      }
      let att;
      if (tumbling) {
        const s = tMs / 1000;
        att = attitude(360 * Math.sin(s / 3.7), 170 * Math.sin(s / 1.9), 170 * Math.sin(s / 1.3));
      } else {
        yawRate += (r.normal() * 2 - yawRate * 0.02) * 0.02;
        yawRate = Math.max(-60, Math.min(60, yawRate));
        yaw += yawRate * 0.02;
        att = attitude(yaw, 5 + Math.sin(tMs / 3000), -3 + Math.cos(tMs / 4100));
      }
      const { mag, acc } = readings(att, field);
      engine.accelerometer(tMs, acc[0] + 0.04 * r.normal(), acc[1] + 0.04 * r.normal(), acc[2] + 0.04 * r.normal());
      if (!tumbling) {
        const w = -yawRate * rad;
        engine.gyroscope(tMs, att[6] * w + 0.001 + 0.002 * r.normal(), att[7] * w - 0.0006 + 0.002 * r.normal(), att[8] * w + 0.0008 + 0.002 * r.normal());
      }
      readingsFed += tumbling ? 1 : 2;
      if (tMs % 100 === 0) {
        const extra = magnet ? [20, -10, -25] : [0, 0, 0];
        engine.magnetometer(
          tMs,
          mag[0] + hardIron[0] + extra[0] + 0.4 * r.normal(),
          mag[1] + hardIron[1] + extra[1] + 0.4 * r.normal(),
          mag[2] + hardIron[2] + extra[2] + 0.4 * r.normal(),
        );
        readingsFed++;
        const s = engine.state;
        if (s.disturbed) disturbedReadings++;
        // The page stores each better calibration.
        if (s.calibrationVersion !== lastVersion && engine.calibration.quality !== 'none') {
          stored = { ...engine.calibration };
          lastVersion = s.calibrationVersion;
        }
        if (!tumbling && minute % 10 > 1 && s.headingDeg !== null) {
          errs[Math.floor(minute / 10)].push(headingError(s.headingDeg, trueHeadingOf(att, referenceDevice(s.axis, 0))!));
        }
        const h = s.headingDeg;
        if (h !== null) expect(h >= 0 && h < 360).toBe(true);
      }
      if (tMs % 300_000 === 0) heap.push(process.memoryUsage().heapUsed);
    }
    const rms = errs.filter((e) => e.length).map((e) => Math.sqrt(e.reduce((a, b) => a + b * b, 0) / e.length));
    const growthMb = (Math.max(...heap.slice(1)) - heap[1]) / 1e6;
    console.log(
      `soak: ${MINUTES} min, ${readingsFed} readings, ${restarts} worker restarts, ${disturbedReadings} magnetometer readings flagged; heading RMS per 10 min: ${rms.map((x) => x.toFixed(2)).join(', ')}°; calibration ${stored ? `${stored.solver}-parameter, fit ${stored.fitErrorPercent.toFixed(2)}%` : 'none'}; heap growth after the first 5 min ${growthMb.toFixed(1)} MB`,
    );
    expect(stored).not.toBeNull();
    expect(restarts).toBe(Math.floor((MINUTES - 1e-9) / 15));
    // No drift: the second half of the hour is no worse than the first, within noise.
    const half = Math.floor(rms.length / 2);
    const mean = (xs: number[]) => xs.reduce((a, b) => a + b, 0) / xs.length;
    expect(mean(rms.slice(half))).toBeLessThan(mean(rms.slice(0, half)) * 1.5 + 0.5);
    expect(Math.max(...rms)).toBeLessThan(1.5);
    expect(growthMb).toBeLessThan(30);
  }, 120_000);
});
