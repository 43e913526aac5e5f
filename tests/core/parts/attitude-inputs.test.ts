import { describe, expect, it } from 'vitest';
import { attitudeUpNorth } from '../../../src/core/attitude';
import { startAttitude } from '../../../src/core/parts/heading-correction';
import { type V3, attitude, bodyRate, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../../../src/sim/scenario';
import { feedAccel, feedField, feedGyro, partsWith } from '../../helpers/engine-parts';

const EARTH = worldField(0, 65, 50);
const RAD = Math.PI / 180;

describe('attitude inputs: the accelerometer and gyroscope in the fused attitude', () => {
  it("a phone lying still learns its gyroscope's bias from the gyroscope itself (zero rate)", () => {
    const biasRadS: V3 = [0.012, -0.009, 0.007]; // about half a degree per second: an OS-compensated gyroscope's worst
    const p = partsWith();
    const { mag, acc } = readings(attitude(30, 3, -2), EARTH);
    const noise = rng(4);
    for (let t = 0; t <= 8000; t += 10) {
      feedAccel(p, t, acc);
      feedGyro(p, t, [biasRadS[0] + 0.0005 * noise.normal(), biasRadS[1] + 0.0005 * noise.normal(), biasRadS[2] + 0.0005 * noise.normal()]);
      if (t % 100 === 0) feedField(p, t, mag);
    }
    const b = p.attitude.biasRadS;
    for (let i = 0; i < 3; i++) expect(Math.abs(b[i] - biasRadS[i])).toBeLessThan(0.1 * Math.abs(biasRadS[i]));
  });

  it('between 10 Hz magnetometer readings the drawn heading turns with the gyroscope', () => {
    // A phone turned flat at 90°/s: the field comes every 100 ms (Chrome), the gyroscope every 10 ms.
    const rateDegS = 90;
    const rAt = (tS: number) => attitude(20 + rateDegS * Math.max(0, tS - 1), 0, 0);
    const p = partsWith();
    let worst = 0,
      between = 0;
    for (let t = 0; t <= 4000; t += 10) {
      const r = rAt(t / 1000);
      const { mag, acc } = readings(r, EARTH);
      feedAccel(p, t, acc);
      feedGyro(p, t, bodyRate(rAt, t / 1000, 0.001));
      if (t % 100 === 0) feedField(p, t, mag);
      else if (t > 2000 && t % 100 === 50) {
        // Halfway between field readings: a heading held since the last one would be 4.5° behind.
        const errDeg = headingError(p.state.magneticHeadingDeg, trueHeadingOf(r, referenceDevice('screen-up', 0))!);
        worst = Math.max(worst, errDeg);
        between++;
      }
    }
    expect(p.state.fused).toBe(true);
    expect(between).toBeGreaterThan(10);
    expect(worst).toBeLessThan(1.5);
  });

  it("the accelerometer corrects a fused attitude's tilt: one started 10° off comes upright", () => {
    const p = partsWith();
    const truth = attitude(70, 0, 0);
    const { mag, acc } = readings(truth, EARTH);
    const off = readings(attitude(70, 10, 0), EARTH).acc; // a gravity 10° off, as right after a tumble
    startAttitude(p, 0, off[0], off[1], off[2], mag[0], mag[1], mag[2]);
    const up = new Float64Array(3),
      north = new Float64Array(3);
    const tiltErrDeg = () => {
      attitudeUpNorth(p.attitude, up, north);
      return Math.acos(Math.min(1, (up[0] * acc[0] + up[1] * acc[1] + up[2] * acc[2]) / Math.hypot(...acc))) / RAD;
    };
    expect(tiltErrDeg()).toBeGreaterThan(9.9);
    for (let t = 10; t <= 3000; t += 10) {
      feedGyro(p, t, [0, 0, 0]);
      feedAccel(p, t, acc);
    }
    expect(tiltErrDeg()).toBeLessThan(1);
  });

  it('without gyroscope fusion (--no-gyro) neither input touches an attitude', () => {
    const p = partsWith({ gyroFusion: false });
    const { mag, acc } = readings(attitude(70, 0, 0), EARTH);
    const off = readings(attitude(70, 10, 0), EARTH).acc;
    startAttitude(p, 0, off[0], off[1], off[2], mag[0], mag[1], mag[2]);
    const q0 = Float64Array.from(p.attitude.q);
    for (let t = 10; t <= 1000; t += 10) {
      feedGyro(p, t, [0, 0, 0.5]);
      feedAccel(p, t, acc);
    }
    expect(Array.from(p.attitude.q)).toEqual(Array.from(q0));
  });
});
