/**
 * What the page remembers between visits, in localStorage (small, synchronous, so the first
 * frame already has true north): the last position and a manual declination. Each record is
 * versioned and checked on the way in; a corrupt one is dropped with a message, and a write
 * that fails (storage full, private mode) is reported, never thrown.
 */
export interface StoredPosition {
  latDeg: number;
  lonDeg: number;
  altKm: number;
  /** When the fix was taken (or the position entered), epoch ms. */
  fixMs: number;
  source: 'gps' | 'manual';
}

const POSITION_KEY = 'compass.position.v1';
const DECLINATION_KEY = 'compass.declination.v1';

export interface StorageLike {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export type LoadResult<T> = { value: T | null; problem: string | null };

/** A finite number within [lo, hi]: the check every stored value's fields go through. */
export const finiteIn = (v: unknown, lo: number, hi: number): v is number => typeof v === 'number' && Number.isFinite(v) && v >= lo && v <= hi;

export function validPosition(v: unknown): v is StoredPosition {
  const p = v as StoredPosition;
  return (
    typeof v === 'object' &&
    v !== null &&
    finiteIn(p.latDeg, -90, 90) &&
    finiteIn(p.lonDeg, -180, 180) &&
    finiteIn(p.altKm, -12, 100) &&
    finiteIn(p.fixMs, 0, 8.64e15) &&
    (p.source === 'gps' || p.source === 'manual')
  );
}

function load<T>(storage: StorageLike | null, key: string, what: string, valid: (v: unknown) => v is T): LoadResult<T> {
  if (!storage) return { value: null, problem: null };
  let text: string | null;
  try {
    text = storage.getItem(key);
  } catch {
    return { value: null, problem: `The ${what} saved on this phone could not be read (storage is blocked).` };
  }
  if (text === null) return { value: null, problem: null };
  try {
    const v: unknown = JSON.parse(text);
    if (valid(v)) return { value: v, problem: null };
  } catch {
    /* falls through */
  }
  forget(storage, key);
  return { value: null, problem: `The ${what} saved on this phone was damaged and has been ignored.` };
}

/** Removes a record that is not to be used again; storage that refuses even that is left as it is. */
function forget(storage: StorageLike | null, key: string): void {
  try {
    storage?.removeItem(key);
  } catch {
    /* nothing more to do */
  }
}

/** Stores `value` as JSON under `key` (null removes it); a message for the user when it cannot. */
export function saveJson(storage: StorageLike | null, key: string, value: unknown, what: string): string | null {
  if (!storage) return `There is no storage here, so the ${what} will not be remembered.`;
  try {
    if (value === null) storage.removeItem(key);
    else storage.setItem(key, JSON.stringify(value));
    return null;
  } catch {
    return `The ${what} could not be saved on this phone (storage full or blocked); what you set is used until you close the app.`;
  }
}

/** A fix dated this far after now is not one: the phone's clock, or the record, is wrong. */
const FUTURE_SLACK_MS = 5 * 60_000;

/**
 * The last position, or null with the reason. One dated in the future is dropped: it would look
 * fresh for as long as the clock stayed behind it, and a stale position would be used as a new one.
 */
export function loadPosition(s: StorageLike | null, nowMs = Date.now()): LoadResult<StoredPosition> {
  const r = load(s, POSITION_KEY, 'last position', validPosition);
  if (!r.value || r.value.fixMs <= nowMs + FUTURE_SLACK_MS) return r;
  forget(s, POSITION_KEY);
  return {
    value: null,
    problem:
      "The last position saved on this phone is dated in the future (was the phone's clock changed?), so it has been ignored: ask for your location again.",
  };
}
export const savePosition = (s: StorageLike | null, p: StoredPosition) => saveJson(s, POSITION_KEY, p, 'position');

const validDeclination = (v: unknown): v is { declinationDeg: number } =>
  typeof v === 'object' && v !== null && finiteIn((v as { declinationDeg: unknown }).declinationDeg, -180, 180);
export const loadManualDeclination = (s: StorageLike | null) => {
  const r = load(s, DECLINATION_KEY, 'manual declination', validDeclination);
  return { value: r.value?.declinationDeg ?? null, problem: r.problem };
};
export const saveManualDeclination = (s: StorageLike | null, declinationDeg: number | null) =>
  saveJson(s, DECLINATION_KEY, declinationDeg === null ? null : { declinationDeg }, 'declination');

/** localStorage, or null where even touching it throws (some privacy modes). */
export function browserStorage(): StorageLike | null {
  try {
    return globalThis.localStorage ?? null;
  } catch {
    return null;
  }
}
