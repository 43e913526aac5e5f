/** Places as people paste them, and the compass's own links: each read right, or refused with a message. */
import { describe, expect, it } from 'vitest';
import { buildNavLink, followNorth, parseNavLink } from '../../src/nav/link';
import { parsePlace } from '../../src/nav/place';

// Helsinki Cathedral: 60.170278°N 24.952222°E (60°10′13″N 24°57′08″E).
const LAT = 60.170278,
  LON = 24.952222;
const near = (text: string, lat: number, lon: number, tolDeg = 1e-4) => {
  const r = parsePlace(text);
  if (!r.ok) throw new Error(`${text}: ${r.message}`);
  expect(Math.abs(r.place.latDeg - lat), text).toBeLessThan(tolDeg);
  expect(Math.abs(r.place.lonDeg - lon), text).toBeLessThan(tolDeg);
  return r.place;
};

describe('parsePlace', () => {
  it('reads decimal degrees, degrees-minutes-seconds and degrees-minutes in the usual spellings', () => {
    near('60.170278, 24.952222', LAT, LON);
    near('60.170278 24.952222', LAT, LON);
    near('-33.8568, 151.2153', -33.8568, 151.2153);
    near('60°10′13″N 24°57′08″E', LAT, LON, 2e-4);
    near('60°10\'13"N, 24°57\'08"E', LAT, LON, 2e-4);
    near('N 60°10.2167′ E 24°57.1333′', LAT, LON, 2e-4);
    near('33°51′24″S 151°12′55″E', -33.8567, 151.2153, 2e-4);
    near('60.170278N 24.952222E', LAT, LON);
  });

  it("reads UTM and MGRS (the Eiffel Tower's published references), at 1 m to 10 km precision", () => {
    near('31 N 448251 5411932', 48.8582, 2.2945, 3e-5);
    near('31U 448251 5411932', 48.8582, 2.2945, 3e-5);
    near('31U DQ 48251 11932', 48.8582, 2.2945, 3e-5);
    near('31UDQ4825111932', 48.8582, 2.2945, 3e-5);
    near('31UDQ4811', 48.8582, 2.2945, 0.01);
    // Latitude band S (32–40°N) read as a band, not as the southern hemisphere: Sicily.
    const p = near('33S 500000 4000000', 36.14, 15, 0.01);
    expect(p.how).toMatch(/band S/);
    near('33 S 500000 6000000', -36.14, 15, 0.01);
  });

  it('reads geo: URIs and links from the maps people use', () => {
    near('geo:60.170278,24.952222', LAT, LON);
    near('geo:60.170278,24.952222,12;u=35', LAT, LON);
    expect(near('geo:0,0?q=60.170278,24.952222(Cathedral)', LAT, LON).name).toBe('Cathedral');
    near('https://www.google.com/maps/@60.170278,24.952222,17z', LAT, LON);
    near('https://www.google.com/maps/place/Helsinki+Cathedral/@60.17,24.95,17z/data=!3m1!4b1!4m6!3m5!1s0x0:0x0!8m2!3d60.170278!4d24.952222', LAT, LON);
    near('https://www.google.com/maps/dir/?api=1&destination=60.170278,24.952222', LAT, LON);
    near('https://maps.google.com/?q=60.170278,24.952222', LAT, LON);
    near('https://maps.apple.com/?ll=60.170278,24.952222&q=Cathedral', LAT, LON);
    near('https://www.openstreetmap.org/?mlat=60.170278&mlon=24.952222#map=17/60.17/24.95', LAT, LON);
    near('https://www.openstreetmap.org/#map=17/60.170278/24.952222', LAT, LON);
    near('https://www.bing.com/maps?cp=60.170278~24.952222&lvl=17', LAT, LON);
    near('https://compass.example/#to=60.170278,24.952222&name=Cathedral', LAT, LON);
  });

  it('refuses what it cannot read, saying what it accepts; never a guess', () => {
    for (const bad of [
      '',
      'Helsinki',
      '60.17',
      '91, 24',
      '60, 181',
      'geo:60.17',
      'geo:1,2;crs=epsg:3067',
      'geo:0,0?q=cafe',
      'https://www.google.com/maps/search/cafe',
      'https://',
      '61 Z 1 2',
      '31UDQ481',
      '60°N 200°E',
    ]) {
      const r = parsePlace(bad);
      expect(r.ok, bad).toBe(false);
      if (!r.ok) expect(r.message.length, bad).toBeGreaterThan(10);
    }
  });
});

describe('compass links', () => {
  it('a link made by the app reads back as the same destination, name and bearing', () => {
    const url = buildNavLink('https://compass.example/', {
      to: { latDeg: LAT, lonDeg: LON },
      name: 'Cathedral steps',
      followDeg: 123.4,
      north: 'grid',
      unit: null,
    });
    expect(url.startsWith('https://compass.example/#')).toBe(true);
    const r = parseNavLink(new URL(url).hash);
    expect(r.ok && r.link).toEqual({ to: { latDeg: LAT, lonDeg: LON }, name: 'Cathedral steps', followDeg: 123.4, north: 'grid', unit: null });
  });

  it('no link is no link; a bearing alone is a bearing in true north unless it says otherwise', () => {
    expect(parseNavLink('')).toEqual({ ok: true, link: null });
    expect(parseNavLink('#metrics')).toEqual({ ok: true, link: null });
    const r = parseNavLink('#follow=250');
    expect(r.ok && r.link).toEqual({ to: null, name: null, followDeg: 250, north: null, unit: null });
    expect(r.ok && r.link && followNorth(r.link)).toBe('true');
  });

  it('a damaged or partial link is refused whole, with a message, never a wrong target', () => {
    for (const bad of [
      '#to=60.17',
      '#to=60.17,',
      '#to=60.17,24.95,3',
      '#to=91,0',
      '#to=abc,def',
      '#to=60.17,24.95&follow=400',
      '#to=60.17,24.95&north=up',
      '#to=60.17,24.95&zoom=3',
      '#name=x',
      '#to=6e1,24',
    ]) {
      const r = parseNavLink(bad);
      expect(r.ok, bad).toBe(false);
      if (!r.ok) expect(r.message, bad).toMatch(/not|neither|does not know/);
    }
  });

  it('a link that gives a destination (or any part) twice is refused: which one was meant cannot be told', () => {
    for (const bad of ['#to=60.17,24.95&to=-33.92,18.42', '#to=60.17,24.95&follow=10&follow=20', '#to=60.17,24.95&unit=deg&unit=grad']) {
      const r = parseNavLink(bad);
      expect(r.ok, bad).toBe(false);
      if (!r.ok) expect(r.message, bad).toMatch(/more than once, so which was meant cannot be told; it was not used/);
    }
    // The app's own switch beside a link is not a repeat.
    expect(parseNavLink('#to=60.17,24.95&metrics').ok).toBe(true);
  });
});
