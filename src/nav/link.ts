/**
 * Links that open the compass with a destination: `#to=LAT,LON&name=…&follow=DEG&north=…`.
 * In the fragment, so a link never sends the place to any server (this one included) and opens
 * offline from the installed app. A link that is wrong in any part is refused whole, with a
 * message: a partial link must never become a wrong target.
 */
import { cleanName } from './typed';
import { type AngleUnit, type NorthReference, isAngleUnit, isNorthReference } from './units';

export interface NavLink {
  to: { latDeg: number; lonDeg: number } | null;
  name: string | null;
  /** A bearing to follow, degrees in `north` (true north when the link names none). */
  followDeg: number | null;
  /** The north the link's bearing is in, and the screen is shown in for this visit; null: not named. */
  north: NorthReference | null;
  /** The unit the screen is shown in for this visit; null: not named. */
  unit: AngleUnit | null;
}

/** The north a link's bearing is read in. */
export const followNorth = (l: NavLink): NorthReference => l.north ?? 'true';
/** `link: null` when the address carries no link at all. */
export type NavLinkResult = { ok: true; link: NavLink | null } | { ok: false; message: string };

const KEYS = new Set(['to', 'name', 'follow', 'north', 'unit']);
/** Switches of the app itself that may sit in the address and are not a link (see page/metrics.ts). */
const APP_SWITCHES = new Set(['metrics']);
const NUMBER = /^[+-]?\d{1,3}(?:\.\d{1,15})?$/;

/** Reads the fragment (or query) of the address the app was opened at; `link: null` when it carries none. */
export function parseNavLink(hashOrSearch: string): NavLinkResult {
  const raw = hashOrSearch.replace(/^[#?]/, '');
  if (raw === '') return { ok: true, link: null };
  let params: URLSearchParams;
  try {
    params = new URLSearchParams(raw);
  } catch {
    return { ok: false, message: 'This link is damaged: its address cannot be read.' };
  }
  const keys = [...params.keys()].filter((k) => !APP_SWITCHES.has(k));
  if (keys.length === 0) return { ok: true, link: null };
  // A mistyped key (#too=…) is named, never silently ignored.
  const unknown = [...new Set(keys.filter((k) => !KEYS.has(k)))];
  if (unknown.length) {
    const names = unknown.map((k) => `"${cleanName(k)?.slice(0, 20) ?? '?'}"`).join(', ');
    return {
      ok: false,
      message: `This link has ${unknown.length === 1 ? 'a part' : 'parts'} the compass does not know (${names}; it knows to, name, follow, north and unit); it was not used. Ask for a new link.`,
    };
  }
  // A key given twice (#to=…&to=…) is two answers to one question: which one the sender meant
  // cannot be known, so neither is used.
  const repeated = [...new Set(keys.filter((k, i) => keys.indexOf(k) !== i))];
  if (repeated.length) {
    return {
      ok: false,
      message: `This link gives ${repeated.map((k) => `"${k}"`).join(' and ')} more than once, so which was meant cannot be told; it was not used. Ask for a new link.`,
    };
  }
  const link: NavLink = { to: null, name: null, followDeg: null, north: null, unit: null };
  const to = params.get('to');
  if (to !== null) {
    const parts = to.split(',');
    if (parts.length !== 2 || !parts.every((p) => NUMBER.test(p.trim()))) {
      return {
        ok: false,
        message: `This link's destination "${to}" is not a latitude,longitude pair in degrees (for example 60.1699,24.9384); it was not used.`,
      };
    }
    const [lat, lon] = parts.map(Number);
    if (Math.abs(lat) > 90 || Math.abs(lon) > 180) return { ok: false, message: `This link's destination ${lat},${lon} is not on the Earth; it was not used.` };
    link.to = { latDeg: lat, lonDeg: lon };
  }
  const name = params.get('name');
  // Bidi controls stripped: a name must not reorder the line it is shown in.
  if (name !== null) link.name = cleanName(name);
  const follow = params.get('follow');
  if (follow !== null) {
    if (!NUMBER.test(follow) || !(Number(follow) >= 0 && Number(follow) <= 360))
      return { ok: false, message: `This link's bearing "${follow}" is not a number of degrees from 0 to 360; it was not used.` };
    link.followDeg = Number(follow) % 360;
  }
  const north = params.get('north');
  if (north !== null) {
    if (!isNorthReference(north)) return { ok: false, message: `This link's north "${north}" is not true, magnetic or grid; it was not used.` };
    link.north = north;
  }
  const unit = params.get('unit');
  if (unit !== null) {
    if (!isAngleUnit(unit)) return { ok: false, message: `This link's unit "${unit}" is not deg, mil-nato, mil-6000, mil-6300 or grad; it was not used.` };
    link.unit = unit;
  }
  if (link.to === null && link.followDeg === null) return { ok: false, message: 'This link has neither a destination nor a bearing; it was not used.' };
  return { ok: true, link };
}

/** The link for a destination (and a bearing in its north), on the app's own address. */
export function buildNavLink(base: string, link: NavLink): string {
  const p = new URLSearchParams();
  if (link.to) p.set('to', `${link.to.latDeg.toFixed(6)},${link.to.lonDeg.toFixed(6)}`);
  if (link.name) p.set('name', link.name);
  if (link.followDeg !== null) {
    p.set('follow', link.followDeg.toFixed(1));
    p.set('north', link.north ?? 'true');
  }
  if (link.unit) p.set('unit', link.unit);
  const url = new URL(base);
  url.hash = p.toString();
  url.search = '';
  return url.href;
}
