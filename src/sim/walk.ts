/**
 * A synthetic walk with known truth: a phone carried the way people carry one (in front, screen
 * up, or upright for the camera), by someone who never stops: the heading wanders through turns
 * and corners, each step rocks the phone by a few degrees and bounces it by a couple of m/s², the
 * gyroscope keeps a residual bias the OS did not remove, and the magnetometer has noise and, when
 * asked, a disturbance. Readings are what a W3C device would report, made from the attitude and
 * the world field independently of the engine (scenario.ts).
 *
 * The gyroscope's rates come from the attitude itself: ω = vee(Rᵀ·Ṙ) between consecutive
 * samples, so a turn in the truth is exactly what the gyroscope reports, plus bias and noise.
 */
import { type M3, type V3, G, attitude, bodyRate, multiply, quaternionOf, rng, rotZ, toDevice, worldField } from './scenario';

export interface WalkSpec {
  seed: number;
  seconds: number;
  /** Field at the place: declination, inclination (degrees), strength (µT). */
  declinationDeg: number;
  inclinationDeg: number;
  fieldUt: number;
  hold: 'flat' | 'upright';
  /** Rates, Hz: accelerometer and gyroscope together, and the magnetometer. */
  imuHz: number;
  magHz: number;
  /** Residual gyroscope bias, rad/s, device frame. */
  gyroBiasRadS: V3;
  /** Noise (1σ per axis): magnetometer µT, accelerometer m/s², gyroscope rad/s. */
  magNoiseUt: number;
  accNoise: number;
  gyroNoiseRadS: number;
  /** Added to the field in the device frame at time t (s): a magnet carried, or passed. */
  disturbanceUt?: (tS: number, deviceFromWorld: M3) => V3;
  /** Mean turn rate of the wandering heading, deg/s (the sign changes as corners come). */
  turnDegS?: number;
  /**
   * The platform's own fused attitude (AbsoluteOrientationSensor, iOS's CoreMotion), device →
   * ENU with magnetic north, at the IMU's rate when given: the true attitude with this heading
   * error added at time t (s), degrees: a bend, a drift, a wrong start.
   */
  platformErrorDeg?: (tS: number) => number;
}

/** A reading; `q` is the platform's quaternion [x, y, z, w] for kind 'orient'. */
export interface WalkReading {
  kind: 'acc' | 'gyro' | 'mag' | 'orient';
  tMs: number;
  v: V3;
  q?: [number, number, number, number];
}
export interface Walk {
  readings: WalkReading[];
  /** True heading of the reference direction (screen-up flat, camera upright) at a time, degrees. */
  truthAt: (tMs: number) => number;
}

const rad = (d: number) => (d * Math.PI) / 180;

/** The attitude at time t: a wandering heading, the pose, and the rock of each step (~1.8 Hz). */
function poseAt(spec: WalkSpec, tS: number, phase: number[]): { yaw: number; pitch: number; roll: number } {
  const turn = spec.turnDegS ?? 25;
  // The heading: a slow wander plus corners, always moving.
  const yaw = 40 + turn * (8 * Math.sin((2 * Math.PI * tS) / 47 + phase[0]) + 3 * Math.sin((2 * Math.PI * tS) / 13 + phase[1])) + 0.3 * turn * tS;
  const step = 2 * Math.PI * 1.8 * tS + phase[2];
  const basePitch = spec.hold === 'flat' ? 8 : 80;
  return { yaw, pitch: basePitch + 2.5 * Math.sin(step), roll: 3 * Math.sin(step / 2 + phase[3]) };
}

export function makeWalk(spec: WalkSpec): Walk {
  const r = rng(spec.seed);
  const phase = [r.uniform(), r.uniform(), r.uniform(), r.uniform()].map((p) => p * 2 * Math.PI);
  const field = worldField(spec.declinationDeg, spec.inclinationDeg, spec.fieldUt);
  const out: WalkReading[] = [];
  const dtImu = 1 / spec.imuHz;
  const magEvery = Math.max(1, Math.round(spec.imuHz / spec.magHz));
  const rAt = (tS: number): M3 => {
    const p = poseAt(spec, tS, phase);
    return attitude(p.yaw, p.pitch, p.roll);
  };
  for (let k = 0; k * dtImu <= spec.seconds; k++) {
    const tS = k * dtImu,
      tMs = 1000 + tS * 1000;
    const R = rAt(tS);
    const w = bodyRate(rAt, tS, dtImu);
    out.push({ kind: 'gyro', tMs, v: [0, 1, 2].map((i) => w[i] + spec.gyroBiasRadS[i] + spec.gyroNoiseRadS * r.normal()) as V3 });
    // Steps: a vertical bounce and a fore-aft surge, in the world frame.
    const step = 2 * Math.PI * 1.8 * tS + phase[2];
    const linear: V3 = [0.6 * Math.sin(step + 1), 0.6 * Math.cos(step + 1), 2 * Math.sin(2 * step)];
    const f = toDevice(R, [linear[0], linear[1], G + linear[2]]);
    out.push({ kind: 'acc', tMs, v: [0, 1, 2].map((i) => f[i] + spec.accNoise * r.normal()) as V3 });
    if (spec.platformErrorDeg) {
      // Magnetic north is the declination east of true north: turning the world back by it (and
      // by the error, the other way) gives the attitude the platform reports.
      const q = quaternionOf(multiply(rotZ(spec.declinationDeg - spec.platformErrorDeg(tS)), R));
      out.push({ kind: 'orient', tMs, v: [0, 0, 0], q });
    }
    if (k % magEvery === 0) {
      const m = toDevice(R, field);
      const extra = spec.disturbanceUt ? spec.disturbanceUt(tS, R) : [0, 0, 0];
      out.push({ kind: 'mag', tMs, v: [0, 1, 2].map((i) => m[i] + extra[i] + spec.magNoiseUt * r.normal()) as V3 });
    }
  }
  const ref: V3 = spec.hold === 'flat' ? [0, 1, 0] : [0, 0, -1];
  return {
    readings: out,
    truthAt: (tMs: number) => {
      const R = rAt((tMs - 1000) / 1000);
      const wv = [R[0] * ref[0] + R[1] * ref[1] + R[2] * ref[2], R[3] * ref[0] + R[4] * ref[1] + R[5] * ref[2]];
      return ((((Math.atan2(wv[0], wv[1]) * 180) / Math.PI) % 360) + 360) % 360;
    },
  };
}

/** Feeds a walk to anything with the engine's reading methods, calling `onMag` after each magnetometer reading. */
export function feedWalk(
  walk: Walk,
  sink: {
    accelerometer(t: number, x: number, y: number, z: number): unknown;
    gyroscope(t: number, x: number, y: number, z: number): unknown;
    magnetometer(t: number, x: number, y: number, z: number): unknown;
    orientationQuaternion?(t: number, x: number, y: number, z: number, w: number, source: 'absolute-orientation'): unknown;
  },
  onMag: (tMs: number) => void = () => {},
  opts: { gyro?: boolean; source?: 'raw' | 'platform' } = {},
): void {
  // The default paths: the platform's attitude and the gyroscope, as the app feeds them (no raw field).
  const platform = opts.source === 'platform';
  for (const rd of walk.readings) {
    if (rd.kind === 'gyro') {
      if (opts.gyro !== false) sink.gyroscope(rd.tMs, rd.v[0], rd.v[1], rd.v[2]);
    } else if (rd.kind === 'orient') {
      if (platform && rd.q) {
        sink.orientationQuaternion?.(rd.tMs, rd.q[0], rd.q[1], rd.q[2], rd.q[3], 'absolute-orientation');
        onMag(rd.tMs);
      }
    } else if (platform) continue;
    else if (rd.kind === 'acc') sink.accelerometer(rd.tMs, rd.v[0], rd.v[1], rd.v[2]);
    else {
      sink.magnetometer(rd.tMs, rd.v[0], rd.v[1], rd.v[2]);
      onMag(rd.tMs);
    }
  }
}

export const walkDefaults: Omit<WalkSpec, 'seed' | 'seconds'> = {
  declinationDeg: 1.5,
  inclinationDeg: 61,
  fieldUt: 47,
  hold: 'flat',
  imuHz: 100,
  magHz: 50,
  gyroBiasRadS: [0, 0, 0],
  magNoiseUt: 0.5,
  accNoise: 0.05,
  gyroNoiseRadS: 0.003,
  turnDegS: 25,
};

export { rad };
