/**
 * Gravity from the accelerometer, for the tilt compass (no gyroscope) and the calibration's
 * sample gate: a low-pass of the specific force on timestamps, with free fall and strong
 * acceleration not taken as gravity; and how hard the phone is being shaken, which sets how much
 * the accelerometer's direction is believed (here and in the gyroscope fusion).
 */
import { EVERY_STEP, RESTART_AFTER_1S, type StepRule, lowPassGain, restartAfter } from './low-pass';

import { norm3 } from './norm3';

/** Standard gravity, m/s² (the CGPM's 9.80665, the unit of the W3C sensors' "g"). */
export const G = 9.80665;

export interface GravitySettings {
  /** Low-pass time constant of the gravity estimate, s (0 turns it off). */
  timeConstantS: number;
  /** Outside this many g, a reading is free fall or a shock, not gravity. */
  freeFallG: number;
  shockG: number;
  /** The shaking is the RMS of |a| − g over about this long, s. */
  shakeTimeConstantS: number;
  /** A gap longer than this restarts the estimate at the next reading, s. */
  maxGapS: number;
  /**
   * A reading this far from the estimate in direction (rad), with |a| within `followShare` of g,
   * is the phone turning to a new pose, not shaking: the estimate then follows it with
   * `followTimeConstantS`, and counts as settling for `settleS` after, s.
   */
  followLagRad: number;
  followShare: number;
  followTimeConstantS: number;
  settleS: number;
}

export const defaultGravitySettings: Readonly<GravitySettings> = {
  timeConstantS: 0.12,
  freeFallG: 0.5,
  shockG: 2,
  shakeTimeConstantS: 1,
  maxGapS: 1,
  followLagRad: 0.035,
  followShare: 0.05,
  followTimeConstantS: 0.03,
  settleS: 0.3,
};

export interface GravityState {
  readonly settings: GravitySettings;
  /** A gap longer than `maxGapS` starts the estimates afresh. */
  readonly gapRule: StepRule;
  /** The estimate, m/s², device frame (up when still). */
  readonly g: Float64Array;
  have: boolean;
  lastTMs: number;
  /** Mean square of (|a| − g), (m/s²)². */
  shakeVar: number;
  /** Readings in free fall or under strong acceleration, not used as gravity. */
  discounted: number;
  /**
   * The accelerometer's direction, averaged over about `shakeTimeConstantS`, and the mean square
   * of each reading's angle from it (rad²): a step's surge or a turn's pull tilts the direction
   * without changing |a|, which `shakeVar` cannot see.
   */
  readonly slowDirection: Float64Array;
  scatterVar: number;
  /**
   * The same estimate for the tilt compass, which follows a new pose instead of averaging it in
   * (with `followTimeConstantS` while the direction moves and |a| does not); the last reading's
   * angle from it, rad; and until when it is still settling on a new pose, ms. (The plain
   * estimate above stays for the calibration's sample gate and the fusion's start.)
   */
  readonly pose: Float64Array;
  lagRad: number;
  settleUntilTMs: number;
}

export function createGravity(settings: Partial<GravitySettings> = {}): GravityState {
  const merged = { ...defaultGravitySettings, ...settings };
  return {
    settings: merged,
    gapRule: restartAfter(merged.maxGapS),
    g: new Float64Array(3),
    have: false,
    lastTMs: -Infinity,
    shakeVar: 0,
    discounted: 0,
    slowDirection: new Float64Array(3),
    scatterVar: 0,
    pose: new Float64Array(3),
    lagRad: 0,
    settleUntilTMs: -Infinity,
  };
}

export function resetGravity(s: GravityState): void {
  s.have = false;
  s.lastTMs = -Infinity;
}

/** One accelerometer reading (m/s², specific force, device frame). Returns |a|. */
export function updateGravity(s: GravityState, tMs: number, x: number, y: number, z: number): number {
  const st = s.settings,
    g = s.g;
  const dtS = (tMs - s.lastTMs) / 1000;
  const norm = Math.sqrt(x * x + y * y + z * z);
  const dev = norm - G;
  const k = lowPassGain(dtS, st.shakeTimeConstantS, s.gapRule);
  s.shakeVar += k * (dev * dev - s.shakeVar);
  if (norm > 0) {
    const d = s.slowDirection;
    const ux = x / norm,
      uy = y / norm,
      uz = z / norm;
    if (k === 1) {
      d[0] = ux;
      d[1] = uy;
      d[2] = uz;
      s.scatterVar = 0;
    } else {
      d[0] += k * (ux - d[0]);
      d[1] += k * (uy - d[1]);
      d[2] += k * (uz - d[2]);
      const dx = ux - d[0],
        dy = uy - d[1],
        dz = uz - d[2];
      s.scatterVar += k * (dx * dx + dy * dy + dz * dz - s.scatterVar);
    }
  }
  const p = s.pose;
  if (!s.have || st.timeConstantS <= 0 || dtS > st.maxGapS) {
    g[0] = x;
    g[1] = y;
    g[2] = z;
    p[0] = x;
    p[1] = y;
    p[2] = z;
    s.lagRad = 0;
    s.have = true;
  } else {
    const notGravity = norm < st.freeFallG * G || norm > st.shockG * G;
    if (notGravity) s.discounted++;
    const a = notGravity ? 0 : lowPassGain(dtS, st.timeConstantS, EVERY_STEP);
    g[0] += a * (x - g[0]);
    g[1] += a * (y - g[1]);
    g[2] += a * (z - g[2]);
    // A new pose (the direction moved, |a| did not): follow it rather than average it in.
    const pn = norm3(p[0], p[1], p[2]);
    const cos = norm > 0 && pn > 0 ? (x * p[0] + y * p[1] + z * p[2]) / (norm * pn) : 1;
    s.lagRad = Math.acos(Math.max(-1, Math.min(1, cos)));
    // (Not while the phone is being shaken: a walker's sway passes through |a| = g twice a step.)
    const turning = s.lagRad > st.followLagRad && Math.abs(dev) < st.followShare * G && Math.sqrt(s.shakeVar) < st.followShare * G;
    if (turning) s.settleUntilTMs = tMs + st.settleS * 1000;
    const ap = notGravity ? 0 : lowPassGain(dtS, turning ? st.followTimeConstantS : st.timeConstantS, EVERY_STEP);
    p[0] += ap * (x - p[0]);
    p[1] += ap * (y - p[1]);
    p[2] += ap * (z - p[2]);
  }
  s.lastTMs = tMs;
  return norm;
}

/** Whether gravity is still settling on a new pose at time tMs: a heading now is of a pose still being measured. */
export function gravitySettling(s: GravityState, tMs: number): boolean {
  return tMs < s.settleUntilTMs;
}

/** How widely the accelerometer's direction scatters now, radians (1σ): the tilt error a shaken phone's compass has. */
export function directionScatterRad(s: GravityState): number {
  return Math.sqrt(Math.max(0, s.scatterVar));
}

/** How far the accelerometer's direction may be from up now, from the shaking, radians (1σ-ish). */
export function shakeTiltRad(s: GravityState): number {
  return Math.atan(Math.sqrt(s.shakeVar) / G);
}

/**
 * How widely the accelerometer's direction scatters about its own mean, seen in the world frame
 * (the tilt residuals of the fusion): the spread, not the mean, because a tilt that is simply
 * wrong shows as a steady offset that the fusion should correct quickly, while walking, running
 * and swinging show as scatter that it should average out. Horizontal accelerations (a step's
 * surge, a turn's centripetal pull) scatter the direction without changing |a|, which is why
 * this is measured here and not from |a| alone.
 */
export interface DirectionSpread {
  timeConstantS: number;
  mean: Float64Array;
  variance: number;
  lastTMs: number;
}

export function createDirectionSpread(timeConstantS = 1): DirectionSpread {
  return { timeConstantS, mean: new Float64Array(2), variance: 0, lastTMs: -Infinity };
}

/** Notes one residual (world east and north parts of the measured up); returns the spread, rad (1σ per axis). */
export function updateDirectionSpread(s: DirectionSpread, tMs: number, rx: number, ry: number): number {
  const dtS = (tMs - s.lastTMs) / 1000;
  s.lastTMs = tMs;
  const k = lowPassGain(dtS, s.timeConstantS, RESTART_AFTER_1S);
  const m = s.mean;
  if (k === 1) {
    m[0] = rx;
    m[1] = ry;
    s.variance = 0;
    return 0;
  }
  const dx = rx - m[0],
    dy = ry - m[1];
  m[0] += k * dx;
  m[1] += k * dy;
  s.variance += k * ((dx * dx + dy * dy) / 2 - s.variance);
  return Math.sqrt(s.variance);
}
