/**
 * What the navigation keeps on the phone: the unit and north chosen, the destination, the last few
 * destinations, whether the sky is drawn, and a sun correction the user kept. Each is checked when
 * read: a damaged value is dropped with a message, never used.
 */
import { type AngleUnit, type NorthReference, isAngleUnit, isNorthReference } from '../nav/units';
import { type StorageLike, finiteIn, saveJson } from './stored-settings';

export interface Destination { latDeg: number; lonDeg: number; name: string | null }
export interface SunCorrection { offsetDeg: number; uncertaintyDeg: number; takenMs: number }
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
  return typeof v === 'object' && v !== null && finiteIn(d.latDeg, -90, 90) && finiteIn(d.lonDeg, -180, 180)
    && (d.name === null || (typeof d.name === 'string' && d.name.length <= 80));
}
function validCorrection(v: unknown): v is SunCorrection {
  const c = v as SunCorrection;
  return typeof v === 'object' && v !== null && finiteIn(c.offsetDeg, -180, 180) && finiteIn(c.uncertaintyDeg, 0, 90) && finiteIn(c.takenMs, 0, 8.64e15);
}

export function loadNavPrefs(storage: StorageLike | null): { prefs: NavPrefs; problem: string | null } {
  const prefs = defaultNavPrefs();
  if (!storage) return { prefs, problem: null };
  let text: string | null;
  try { text = storage.getItem(KEY); } catch { return { prefs, problem: 'The navigation settings saved on this phone could not be read (storage is blocked).' }; }
  if (text === null) return { prefs, problem: null };
  let v: Partial<Record<keyof NavPrefs, unknown>>;
  try { v = JSON.parse(text); } catch { v = {}; }
  let damaged = typeof v !== 'object' || v === null;
  if (damaged) v = {};
  const take = <K extends keyof NavPrefs>(k: K, ok: (x: unknown) => boolean) => {
    if (!(k in v)) return;
    if (ok(v[k])) prefs[k] = v[k] as NavPrefs[K]; else damaged = true;
  };
  take('unit', isAngleUnit);
  take('north', isNorthReference);
  take('showSky', (x) => typeof x === 'boolean');
  take('destination', (x) => x === null || validDestination(x));
  take('recent', (x) => Array.isArray(x) && x.length <= RECENT_KEPT && x.every(validDestination));
  take('correction', (x) => x === null || validCorrection(x));
  return { prefs, problem: damaged ? 'Some navigation settings saved on this phone were damaged and have been reset.' : null };
}

export const saveNavPrefs = (storage: StorageLike | null, prefs: NavPrefs): string | null => saveJson(storage, KEY, prefs, 'destination and units');

/** The destination first among the recent ones, the same place (within ~1 m) not twice. */
export function withRecent(recent: Destination[], d: Destination): Destination[] {
  const same = (a: Destination) => Math.abs(a.latDeg - d.latDeg) < 1e-5 && Math.abs(a.lonDeg - d.lonDeg) < 1e-5;
  return [d, ...recent.filter((r) => !same(r))].slice(0, RECENT_KEPT);
}
