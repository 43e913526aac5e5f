/**
 * What the navigation keeps on the phone: the unit and north chosen, the destination, the last few
 * destinations, whether the sky is drawn, and a sun correction the user kept. Each is checked when
 * read: a damaged value is dropped with a message, never used.
 */
import { type SunCorrection, correctionProblem } from '../nav/sun-correction';
import { MAX_NAME_LENGTH, cleanName } from '../nav/typed';
import { type AngleUnit, type NorthReference, isAngleUnit, isNorthReference } from '../nav/units';
import { type StorageLike, finiteIn, saveJson } from './stored-settings';

export type { SunCorrection };
export interface Destination {
  latDeg: number;
  lonDeg: number;
  name: string | null;
}
export interface NavPrefs {
  unit: AngleUnit;
  north: NorthReference;
  showSky: boolean;
  destination: Destination | null;
  recent: Destination[];
  correction: SunCorrection | null;
}

export const RECENT_KEPT = 5;
const KEY = 'compass.navigation.v1';
export const defaultNavPrefs = (): NavPrefs => ({ unit: 'deg', north: 'true', showSky: false, destination: null, recent: [], correction: null });

export function validDestination(v: unknown): v is Destination {
  const d = v as Destination;
  return (
    typeof v === 'object' &&
    v !== null &&
    finiteIn(d.latDeg, -90, 90) &&
    finiteIn(d.lonDeg, -180, 180) &&
    (d.name === null || (typeof d.name === 'string' && d.name.length <= MAX_NAME_LENGTH))
  );
}
/** A destination as kept: its name without bidi or other controls (an older version, or a hand-edited store, may hold them). */
const cleaned = (d: Destination): Destination => ({ latDeg: d.latDeg, lonDeg: d.lonDeg, name: cleanName(d.name) });
function validCorrection(v: unknown): v is SunCorrection {
  const c = v as SunCorrection;
  return typeof v === 'object' && v !== null && typeof c.offsetDeg === 'number' && typeof c.uncertaintyDeg === 'number' && typeof c.takenMs === 'number';
}

/**
 * The kept navigation settings, each checked with its bounds. `nowMs` dates the sun correction:
 * one out of bounds (see nav/sun-correction.ts) is refused with a word, never applied.
 */
export function loadNavPrefs(storage: StorageLike | null, nowMs = Date.now()): { prefs: NavPrefs; problem: string | null } {
  const prefs = defaultNavPrefs();
  if (!storage) return { prefs, problem: null };
  let text: string | null;
  try {
    text = storage.getItem(KEY);
  } catch {
    return { prefs, problem: 'The navigation settings saved on this phone could not be read (storage is blocked).' };
  }
  if (text === null) return { prefs, problem: null };
  let v: Partial<Record<keyof NavPrefs, unknown>>;
  try {
    v = JSON.parse(text);
  } catch {
    v = {};
  }
  let damaged = typeof v !== 'object' || v === null;
  if (damaged) v = {};
  const take = <K extends keyof NavPrefs>(k: K, ok: (x: unknown) => boolean) => {
    if (!(k in v)) return;
    if (ok(v[k])) prefs[k] = v[k] as NavPrefs[K];
    else damaged = true;
  };
  take('unit', isAngleUnit);
  take('north', isNorthReference);
  take('showSky', (x) => typeof x === 'boolean');
  take('destination', (x) => x === null || validDestination(x));
  take('recent', (x) => Array.isArray(x) && x.length <= RECENT_KEPT && x.every(validDestination));
  take('correction', (x) => x === null || validCorrection(x));
  if (prefs.destination) prefs.destination = cleaned(prefs.destination);
  prefs.recent = prefs.recent.map(cleaned);
  const problems = damaged ? ['Some navigation settings saved on this phone were damaged and have been reset.'] : [];
  const why = prefs.correction && correctionProblem(prefs.correction, nowMs);
  if (why) {
    prefs.correction = null;
    problems.push(`The sun correction saved on this phone ${why}: it was not applied. Check against the sun again if you need one.`);
  }
  return { prefs, problem: problems.length ? problems.join(' ') : null };
}

export const saveNavPrefs = (storage: StorageLike | null, prefs: NavPrefs): string | null => saveJson(storage, KEY, prefs, 'destination and units');

/** The destination first among the recent ones, the same place (within ~1 m) not twice. */
export function withRecent(recent: Destination[], d: Destination): Destination[] {
  const same = (a: Destination) => Math.abs(a.latDeg - d.latDeg) < 1e-5 && Math.abs(a.lonDeg - d.lonDeg) < 1e-5;
  return [d, ...recent.filter((r) => !same(r))].slice(0, RECENT_KEPT);
}
