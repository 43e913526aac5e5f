/**
 * Taking a disturbance out of the heading after the fact. A magnet is usually noticed (its
 * strength or dip leaves the local field's) only once it is close, while on its way in it has
 * already bent the field the heading was corrected by. So the engine keeps the last few seconds
 * of gyroscope and tilt inputs and snapshots of the attitude filter; when a disturbance begins,
 * it goes back to the attitude of a couple of seconds ago and runs those inputs again without the
 * field (the tyrex authors' "reprocessing", Michel et al. 2018). Causal: only the present
 * attitude changes, from readings already received.
 *
 * Fixed capacity, allocated once; the oldest input goes when it is full, and a snapshot older
 * than the oldest input kept is never used.
 */
import { type AttitudeState, copyAttitude, createAttitude, gyroUpdate, tiltUpdate } from './attitude';

export interface RewindSettings {
  /** How much history is kept, s. */
  keepS: number;
  /** How often the attitude is snapshotted, s. */
  snapshotEveryS: number;
  /** Inputs kept at most (gyroscope and tilt readings together). */
  capacity: number;
}

export const defaultRewindSettings: Readonly<RewindSettings> = {
  keepS: 4,
  snapshotEveryS: 0.25,
  capacity: 4096,
};

const GYRO = 1,
  TILT = 2;
/** kind, t, x, y, z, sigma */
const STRIDE = 6;

export interface RewindState {
  readonly settings: RewindSettings;
  readonly inputs: Float64Array;
  /** Index of the oldest input, and how many are kept. */
  head: number;
  count: number;
  readonly snaps: AttitudeState[];
  readonly snapTMs: Float64Array;
  snapHead: number;
  snapCount: number;
  /** Times the heading was re-processed. */
  rewinds: number;
}

export function createRewind(settings: Partial<RewindSettings> = {}, attitudeTemplate: AttitudeState = createAttitude()): RewindState {
  const s = { ...defaultRewindSettings, ...settings };
  const slots = Math.ceil(s.keepS / s.snapshotEveryS) + 2;
  return {
    settings: s,
    inputs: new Float64Array(s.capacity * STRIDE),
    head: 0,
    count: 0,
    snaps: Array.from({ length: slots }, () => createAttitude(attitudeTemplate.settings)),
    snapTMs: new Float64Array(slots).fill(-Infinity),
    snapHead: 0,
    snapCount: 0,
    rewinds: 0,
  };
}

export function clearRewind(r: RewindState): void {
  r.count = 0;
  r.snapCount = 0;
}

function push(r: RewindState, kind: number, tMs: number, x: number, y: number, z: number, sigma: number): void {
  const cap = r.settings.capacity;
  const at = ((r.head + r.count) % cap) * STRIDE;
  if (r.count === cap) r.head = (r.head + 1) % cap;
  else r.count++;
  const v = r.inputs;
  v[at] = kind;
  v[at + 1] = tMs;
  v[at + 2] = x;
  v[at + 3] = y;
  v[at + 4] = z;
  v[at + 5] = sigma;
  // Drop what is older than the history kept.
  const keepMs = r.settings.keepS * 1000;
  while (r.count > 0 && v[r.head * STRIDE + 1] < tMs - keepMs) {
    r.head = (r.head + 1) % cap;
    r.count--;
  }
}

export function noteGyro(r: RewindState, tMs: number, x: number, y: number, z: number): void {
  push(r, GYRO, tMs, x, y, z, 0);
}

export function noteTilt(r: RewindState, tMs: number, x: number, y: number, z: number, sigmaRad: number): void {
  push(r, TILT, tMs, x, y, z, sigmaRad);
}

/** Keeps a copy of the attitude now and then. */
export function snapshotAttitude(r: RewindState, att: AttitudeState, tMs: number): void {
  const slots = r.snaps.length;
  if (r.snapCount > 0) {
    const last = (r.snapHead + r.snapCount - 1) % slots;
    if (tMs - r.snapTMs[last] < r.settings.snapshotEveryS * 1000 && tMs >= r.snapTMs[last]) return;
  }
  const at = (r.snapHead + r.snapCount) % slots;
  if (r.snapCount === slots) r.snapHead = (r.snapHead + 1) % slots;
  else r.snapCount++;
  copyAttitude(r.snaps[at], att);
  r.snapTMs[at] = tMs;
}

/**
 * Puts the attitude back to its latest snapshot at or before `toTMs` and runs the gyroscope and
 * tilt inputs since then again (nothing from the field). Returns whether it did; a snapshot older
 * than the inputs kept, or none, leaves the attitude as it is.
 */
export function rewindAttitude(r: RewindState, att: AttitudeState, toTMs: number): boolean {
  const slots = r.snaps.length,
    cap = r.settings.capacity,
    v = r.inputs;
  if (r.count === 0) return false;
  const oldestInputTMs = v[r.head * STRIDE + 1];
  let pick = -1,
    kept = 0;
  for (let i = 0; i < r.snapCount; i++) {
    const at = (r.snapHead + i) % slots;
    const t = r.snapTMs[at];
    if (t > toTMs) break;
    if (t >= oldestInputTMs) {
      pick = at;
      kept = i + 1;
    }
  }
  if (pick < 0) return false;
  const fromTMs = r.snapTMs[pick];
  copyAttitude(att, r.snaps[pick]);
  for (let i = 0; i < r.count; i++) {
    const o = ((r.head + i) % cap) * STRIDE;
    if (v[o + 1] <= fromTMs) continue;
    if (v[o] === GYRO) gyroUpdate(att, v[o + 1], v[o + 2], v[o + 3], v[o + 4]);
    else tiltUpdate(att, v[o + 1], v[o + 2], v[o + 3], v[o + 4], v[o + 5]);
  }
  // The snapshots after it saw the field that has just been taken out: they are history no more.
  r.snapCount = kept;
  r.rewinds++;
  return true;
}
