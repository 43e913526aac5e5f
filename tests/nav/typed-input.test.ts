/**
 * Text as people type and paste it (issue #21): every minus and dash a keyboard or a copied page
 * gives, and decimal commas, are read right or refused, never reinterpreted; words after the
 * numbers become the name; names lose the bidirectional controls that could reorder the line
 * they are shown in (issue #20.5). Truths: the places' published coordinates, and Unicode's
 * list of bidi controls (UAX #9, table 4).
 */
import { describe, expect, it } from 'vitest';
import { parseNavLink } from '../../src/nav/link';
import { parsePlace } from '../../src/nav/place';
import { cleanName, parseTypedNumber } from '../../src/nav/typed';

// Sydney Opera House 33.8568° S 151.2153° E; Helsinki Cathedral 60.1699° N 24.9522° E; a point
// west of Greenwich at the same latitude, so a lost sign in the longitude shows too.
const MINUSES: Array<[string, string]> = [
  ['U+002D hyphen-minus', '-'],
  ['U+2212 minus sign', '\u2212'],
  ['U+2013 en dash', '\u2013'],
  ['U+2010 hyphen', '\u2010'],
  ['U+2011 non-breaking hyphen', '\u2011'],
  ['U+2012 figure dash', '\u2012'],
  ['U+2014 em dash', '\u2014'],
  ['U+FE63 small hyphen-minus', '\uFE63'],
  ['U+FF0D fullwidth hyphen-minus', '\uFF0D'],
];

function place(text: string) {
  const r = parsePlace(text);
  if (!r.ok) throw new Error(`${JSON.stringify(text)} refused: ${r.message}`);
  return r.place;
}

describe('every minus and dash, and decimal commas', () => {
  it.each(MINUSES)('%s is a minus: the south and the west, in every form that has a sign', (_, m) => {
    const cases: Array<[string, number, number]> = [
      [`${m}33.8568, 151.2153`, -33.8568, 151.2153],
      [`${m}33.8568 151.2153`, -33.8568, 151.2153],
      [`60.1699, ${m}24.9522`, 60.1699, -24.9522],
      [`${m}33,8568 ${m}151,2153`, -33.8568, -151.2153],
      [`${m}33°51′24″, 151°12′55″`, -33.8567, 151.2153],
      [`geo:${m}33.8568,151.2153`, -33.8568, 151.2153],
    ];
    for (const [text, lat, lon] of cases) {
      const p = place(text);
      expect(p.latDeg, text).toBeCloseTo(lat, 3);
      expect(p.lonDeg, text).toBeCloseTo(lon, 3);
    }
    expect(parseTypedNumber(`${m}7,5`, -180, 180)).toBe(-7.5);
    expect(parseTypedNumber(`${m}7.5°`, -180, 180)).toBe(-7.5);
  });

  it('decimal commas are read as the settings read them, with the numbers parted by a space or a semicolon', () => {
    for (const text of ['59,3293 18,0686', '59,3293; 18,0686', '59,3293, 18,0686', '59,3293 ; 18,0686']) {
      const p = place(text);
      expect(p.latDeg, text).toBeCloseTo(59.3293, 6);
      expect(p.lonDeg, text).toBeCloseTo(18.0686, 6);
    }
  });

  it('what could be read two ways is refused, never guessed', () => {
    const refused = [
      '59,3293,18,0686', // decimal commas with a bare comma between: which comma parts the numbers?
      '59.3293 18,0686', // a point and a comma
      '60 10 24 56', // degrees and minutes without their marks
      '-33°51′24″S 151°12′55″E', // a minus and a hemisphere letter
      '33-51-24 S, 151-12-55 E', // dashes inside the numbers
      '24°57′E 60°10′N', // longitude first
      '1,234.5 20', // a thousands separator
    ];
    for (const text of refused) {
      const r = parsePlace(text);
      expect(r.ok, text).toBe(false);
      if (!r.ok) expect(r.message.length, text).toBeGreaterThan(20);
    }
    for (const text of ['1,234.5', '12.3.4', '--5', '5-', '−']) expect(parseTypedNumber(text, -1e6, 1e6), text).toBeNull();
  });

  it('words after the numbers are the name; a lone hemisphere letter is not a name', () => {
    const p = place('59.3293,18.0686 Stockholm');
    expect([p.latDeg, p.lonDeg, p.name]).toEqual([59.3293, 18.0686, 'Stockholm']);
    expect(place('59,3293 18,0686 Gamla stan').name).toBe('Gamla stan');
    expect(place('−33.8568 151.2153 Opera House').latDeg).toBe(-33.8568);
    expect(parsePlace('60.17 24.94 E').ok).toBe(false);
    expect(place('60.17 24.94').name).toBeNull();
  });
});

describe('names cannot rewrite the line they are shown in', () => {
  // UAX #9's explicit directional formatting characters and the implicit marks.
  const BIDI = ['\u202A', '\u202B', '\u202C', '\u202D', '\u202E', '\u2066', '\u2067', '\u2068', '\u2069', '\u200E', '\u200F', '\u061C'];

  it('every bidi control is stripped from a typed, linked or pasted name; the letters stay', () => {
    for (const c of BIDI) {
      expect(cleanName(`Hut${c} 9 km`), `U+${c.codePointAt(0)!.toString(16)}`).toBe('Hut 9 km');
      const link = parseNavLink(`#to=60.17,24.95&name=${encodeURIComponent(`${c}mk 01 ta`)}`);
      expect(link.ok && link.link?.name).toBe('mk 01 ta');
      expect(place(`60.17 24.95 Cabin${c}X`).name).toBe('CabinX');
    }
    // Right-to-left letters themselves are kept: only the controls go.
    expect(cleanName('\u202Eשלום\u202C')).toBe('שלום');
    expect(cleanName('\u202E\u202C')).toBeNull();
  });

  it('a name is at most 80 long and never ends in half a character', () => {
    expect(cleanName('x'.repeat(200))!.length).toBe(80);
    const n = cleanName(`${'x'.repeat(79)}😀`)!;
    expect(n).toBe('x'.repeat(79));
  });
});

describe('links', () => {
  it('a mistyped key is named in the refusal, not ignored', () => {
    const r = parseNavLink('#too=60.17,24.95');
    expect(r.ok).toBe(false);
    if (!r.ok) expect(r.message).toMatch(/does not know \("too"; it knows to, name, follow, north and unit\)/);
    expect(parseNavLink('?metrics')).toEqual({ ok: true, link: null });
  });

  it('a bearing of 360 is north; a unit is named for the visit, and a wrong one refused', () => {
    const r = parseNavLink('#follow=360&unit=mil-nato');
    expect(r.ok && r.link).toEqual({ to: null, name: null, followDeg: 0, north: null, unit: 'mil-nato' });
    expect(parseNavLink('#follow=10&unit=furlong').ok).toBe(false);
  });
});
