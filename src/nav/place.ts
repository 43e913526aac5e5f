/**
 * A place typed or pasted by a user: decimal degrees, degrees-minutes-seconds, UTM, MGRS, a geo:
 * URI (RFC 5870) or a link from a map (Google, Apple, OpenStreetMap, Bing, this app's own). What is
 * not understood is refused with a message saying what is accepted: never a guess.
 */
import Mgrs, { Dms, Utm } from 'geodesy/mgrs.js';
import { asciiMinus, cleanName } from './typed';

export interface Place {
  latDeg: number;
  lonDeg: number;
  name: string | null;
  how: string;
}
export type PlaceResult = { ok: true; place: Place } | { ok: false; message: string };

export const PLACE_FORMATS =
  'decimal degrees (60.1699, 24.9384), degrees and minutes (60°10.2′N 24°56.3′E), UTM (35V 385597 6672109), MGRS (35VLG8559772109), a geo: link or a link from a map';

const fail = (message: string): PlaceResult => ({ ok: false, message });
const inRange = (lat: number, lon: number) => Number.isFinite(lat) && Number.isFinite(lon) && Math.abs(lat) <= 90 && Math.abs(lon) <= 180;
const done = (latDeg: number, lonDeg: number, how: string, name: string | null = null): PlaceResult =>
  inRange(latDeg, lonDeg)
    ? { ok: true, place: { latDeg, lonDeg, name, how } }
    : fail(`${latDeg}, ${lonDeg} is not on the Earth: latitude is −90 to 90, longitude −180 to 180.`);

const POINT_NUMBER = '([+-]?\\d{1,3}(?:\\.\\d+)?)';
const COMMA_NUMBER = '([+-]?\\d{1,3}(?:,\\d+)?)';
/** Words after the numbers are a name when they start with a letter (and are not a lone N, S, E or W). */
const NAME = '(?:\\s+(\\p{L}.*))?';
/** "60.17,24.94", "60.17 24.94", "60.17; 24.94", each with an optional name after it. */
const POINT_PAIR = new RegExp(`^${POINT_NUMBER}\\s*[,;\\s]\\s*${POINT_NUMBER}${NAME}$`, 'u');
/**
 * Decimal commas: "59,3293 18,0686", "59,3293; 18,0686", "59,3293, 18,0686". The numbers are
 * then parted by a space or a semicolon, never by a bare comma: "59,3293,18,0686" is refused.
 */
const COMMA_PAIR = new RegExp(`^${COMMA_NUMBER}\\s*(?:;|,\\s|\\s)\\s*${COMMA_NUMBER}${NAME}$`, 'u');

/** Two plain signed decimals (as links carry them, or as typed), and a name after them if any. */
function decimalPair(text: string): { latDeg: number; lonDeg: number; name: string | null } | null {
  const t = text.trim();
  const m = POINT_PAIR.exec(t) ?? COMMA_PAIR.exec(t);
  if (!m) return null;
  const name = m[3] === undefined ? null : m[3].trim();
  if (name !== null && /^[NSEW]$/i.test(name)) return null;
  return { latDeg: Number(m[1].replace(',', '.')), lonDeg: Number(m[2].replace(',', '.')), name: cleanName(name) };
}

function fromLink(url: URL): PlaceResult | null {
  const q = url.searchParams;
  const name = cleanName(q.get('name'));
  const pair = (v: string | null) => (v === null ? null : decimalPair(asciiMinus(v).replace(/~/g, ',')));
  const mlat = q.get('mlat'),
    mlon = q.get('mlon');
  if (mlat !== null && mlon !== null) return done(Number(mlat), Number(mlon), 'OpenStreetMap link', name);
  // Google's place data carries the place itself (!3d lat !4d lon), more exact than the view's centre.
  const data = /!3d(-?\d+(?:\.\d+)?)!4d(-?\d+(?:\.\d+)?)/.exec(url.href);
  if (data) return done(Number(data[1]), Number(data[2]), 'map link', name);
  for (const key of ['to', 'destination', 'daddr', 'q', 'query', 'll', 'coordinate', 'sll', 'cp', 'where']) {
    const p = pair(q.get(key));
    if (p) return done(p.latDeg, p.lonDeg, 'map link', name);
  }
  const hash = new URLSearchParams(url.hash.replace(/^#/, ''));
  const to = pair(hash.get('to'));
  if (to) return done(to.latDeg, to.lonDeg, 'compass link', cleanName(hash.get('name')));
  const map = /(?:^|[#&])map=\d+(?:\.\d+)?\/(-?\d+(?:\.\d+)?)\/(-?\d+(?:\.\d+)?)/.exec(url.hash);
  if (map) return done(Number(map[1]), Number(map[2]), 'OpenStreetMap link', name);
  const at = /\/@(-?\d+(?:\.\d+)?),(-?\d+(?:\.\d+)?)/.exec(url.pathname);
  if (at) return done(Number(at[1]), Number(at[2]), 'map link', name);
  return null;
}

/** RFC 5870: geo:lat,lon[,alt][;params][?q=…]; Android's geo:0,0?q=lat,lon(label) too. */
function fromGeoUri(text: string): PlaceResult {
  const body = text.slice(4);
  const query = body.includes('?') ? decodeURIComponent(body.slice(body.indexOf('?') + 1).replace(/\+/g, ' ')) : '';
  const q = /(?:^|&)q=([^&]*)/.exec(query);
  if (q) {
    const m = /^\s*(-?\d+(?:\.\d+)?)\s*,\s*(-?\d+(?:\.\d+)?)\s*(?:\((.*)\))?/.exec(q[1]);
    if (m) return done(Number(m[1]), Number(m[2]), 'geo: link', cleanName(m[3]));
  }
  const path = body.split(/[?;]/)[0];
  const crs = /;crs=([^;?]*)/i.exec(body);
  if (crs && crs[1].toLowerCase() !== 'wgs84') return fail(`This geo: link is in the ${crs[1]} coordinate system; only WGS84 (the GPS one) is understood.`);
  const m = /^(-?\d+(?:\.\d+)?),(-?\d+(?:\.\d+)?)(?:,-?\d+(?:\.\d+)?)?$/.exec(path.trim());
  if (!m) return fail(`"${text}" is not a geo: link this app understands (geo:60.17,24.94).`);
  if (Number(m[1]) === 0 && Number(m[2]) === 0 && q) return fail(`The geo: link searches for "${q[1]}" rather than giving a position.`);
  return done(Number(m[1]), Number(m[2]), 'geo: link');
}

function fromGrid(text: string): PlaceResult | null {
  const t = text.trim().toUpperCase().replace(/\s+/g, ' ');
  if (/^\d{1,2} ?[C-HJ-NP-X] ?[A-HJ-NP-Z]{2} ?\d+ ?\d*$/.test(t)) {
    try {
      const digits = t.replace(/^\d{1,2} ?[A-Z] ?[A-Z]{2} ?/, '').replace(/ /g, '');
      if (digits.length % 2 !== 0 || digits.length > 10) return fail(`${text}: an MGRS reference has as many easting digits as northing digits (1 to 5 each).`);
      const head = /^(\d{1,2}) ?([A-Z]) ?([A-Z]{2})/.exec(t)!;
      const half = digits.length / 2;
      const ll = Mgrs.parse(`${head[1]}${head[2]} ${head[3]} ${digits.slice(0, half).padEnd(5, '0')} ${digits.slice(half).padEnd(5, '0')}`)
        .toUtm()
        .toLatLon();
      return done(ll.lat, ll.lon, 'MGRS');
    } catch (e) {
      return fail(`${text}: not a valid MGRS reference (${(e as Error).message}).`);
    }
  }
  const u = /^(\d{1,2}) ?([A-Z])? (\d+(?:\.\d+)?) ?M?E? (\d+(?:\.\d+)?) ?M?N?$/.exec(t);
  if (!u) return null;
  const zone = Number(u[1]),
    letter = u[2] ?? 'N',
    e = Number(u[3]),
    n = Number(u[4]);
  if (zone < 1 || zone > 60) return fail(`${text}: a UTM zone is 1 to 60.`);
  if (!/^[C-HJ-NP-X]$/.test(letter)) return fail(`${text}: "${letter}" is neither a hemisphere (N, S) nor a latitude band (C to X).`);
  // One letter is a hemisphere (N/S) or a latitude band (C–X). N reads the same either way; S is
  // the band 32–40°N when the northing, read in the north, lands there, else the south.
  const read = (h: 'N' | 'S') => {
    try {
      return new Utm(zone, h, e, n).toLatLon();
    } catch {
      return null;
    }
  };
  const band = letter >= 'N' ? 'N' : 'S';
  let ll = read(band);
  let how = `UTM zone ${zone}${letter}`;
  if (letter === 'S') {
    const north = read('N');
    if (north && north.lat >= 32 && north.lat < 40) {
      ll = north;
      how += ' (latitude band S, north)';
    } else {
      ll = read('S');
      how += ' (southern hemisphere)';
    }
  }
  if (!ll) return fail(`${text}: easting ${e} m, northing ${n} m is not inside UTM zone ${zone}.`);
  return done(ll.lat, ll.lon, how);
}

/** Two angles with N/S and E/W, in any of the usual spellings (degrees, minutes, seconds). */
function fromAngles(text: string): PlaceResult | null {
  const t = text.trim().replace(/[’']/g, '′').replace(/["”]/g, '″').replace(/º/g, '°');
  let lat: string | null = null,
    lon: string | null = null;
  const suffix = /^(.+?[NS])\s*[,;]?\s*(.+?[EW])$/i.exec(t);
  const prefix = /^([NS].+?)\s*[,;]?\s*([EW].+)$/i.exec(t);
  if (suffix) {
    lat = suffix[1];
    lon = suffix[2];
  } else if (prefix) {
    lat = prefix[1];
    lon = prefix[2];
  } else {
    const parts = t.split(/\s*[,;]\s*/);
    if (parts.length === 2) {
      lat = parts[0];
      lon = parts[1];
    }
  }
  if (lat === null || lon === null) return null;
  // A sign and a hemisphere letter together ("-33°51′S") contradict or repeat each other; and a
  // minus anywhere but in front is no sign at all: refuse both rather than drop the sign.
  for (const part of [lat, lon]) {
    const p = part.trim();
    if (/-/.test(p.slice(1))) return fail(`"${text}": a dash inside a number is not read; write degrees and minutes as 60°10′N.`);
    if (/^[+-]/.test(p) && /[NSEW]/i.test(p)) return fail(`"${text}": give the sign either as a minus in front or as N, S, E or W, not both.`);
    if (/[^\d.°′″\sNSEW+-]/i.test(p)) return null;
  }
  if (/[EW]/i.test(lat) || /[NS]/i.test(lon)) return fail(`"${text}": the latitude comes first (N or S), then the longitude (E or W).`);
  // Dms.parse wants the letter at the end.
  const norm = (s: string) => s.trim().replace(/^([NSEW])\s*(.*)$/i, '$2 $1');
  const la = Dms.parse(norm(lat)),
    lo = Dms.parse(norm(lon));
  if (!Number.isFinite(la) || !Number.isFinite(lo)) return fail(`"${text}" is not a position. Accepted: ${PLACE_FORMATS}.`);
  return done(la, lo, /[°′″\s]\d/.test(t) ? 'degrees, minutes, seconds' : 'decimal degrees');
}

export function parsePlace(input: string): PlaceResult {
  // Every minus and dash as "-", so "−33.86" is the south, never 33.86 read some other way.
  const text = asciiMinus(input).trim();
  if (text === '') return fail(`Enter a place: ${PLACE_FORMATS}.`);
  if (text.length > 2000) return fail('That text is too long to be a position or a map link.');
  if (/^geo:/i.test(text)) return fromGeoUri(text);
  if (/^https?:\/\//i.test(text)) {
    let url: URL;
    try {
      url = new URL(text);
    } catch {
      return fail('That link is not a valid URL.');
    }
    return fromLink(url) ?? fail(`No position in that link: it may point to a search or a place name rather than coordinates. Accepted: ${PLACE_FORMATS}.`);
  }
  const pair = decimalPair(text);
  if (pair) return done(pair.latDeg, pair.lonDeg, 'decimal degrees', pair.name);
  return fromGrid(text) ?? fromAngles(text) ?? fail(`"${text}" is not a position. Accepted: ${PLACE_FORMATS}.`);
}
