/**
 * Text as people type or paste it: the minus signs and dashes a keyboard or a copied page gives,
 * decimal commas, and names that must not rewrite the line they are shown in. Pure.
 */

/**
 * Every character that a keyboard, a phone's autocorrect or a copied page gives for "minus":
 * U+2212 minus (what this app prints), U+2010 hyphen, U+2011 non-breaking hyphen, U+2012 figure
 * dash, U+2013 en dash, U+2014 em dash, U+FE63 small hyphen-minus, U+FF0D fullwidth hyphen-minus.
 */
const MINUS_LIKE = /[\u2212\u2010\u2011\u2012\u2013\u2014\uFE63\uFF0D]/g;

/** The same text with every minus-like character as "-", so a sign is never lost or misread. */
export const asciiMinus = (text: string): string => text.replace(MINUS_LIKE, '-');

/**
 * A number typed by hand: "60.17", "−33,9" (decimal comma), " 9.5° "; null when it is not one
 * plain number, or is outside [min, max]. One decimal separator at most: "1,234.5" is refused,
 * not read as 1.234.
 */
export function parseTypedNumber(text: string, min: number, max: number): number | null {
  const t = asciiMinus(text).trim().replace(/°$/, '').trim().replace(',', '.');
  if (!/^[+-]?(\d+(\.\d*)?|\.\d+)$/.test(t)) return null;
  const v = Number(t);
  return Number.isFinite(v) && v >= min && v <= max ? v : null;
}

/**
 * Bidirectional controls (U+202A–U+202E embeddings and overrides, U+2066–U+2069 isolates,
 * U+200E/U+200F marks, U+061C the Arabic letter mark): in a name they could reorder the text
 * shown after it, so a destination line would read another distance or bearing. Other control
 * characters (C0, DEL, C1) have no business in a name either.
 */
const BIDI_AND_CONTROLS = /[\u202A-\u202E\u2066-\u2069\u200E\u200F\u061C\u0000-\u001F\u007F-\u009F]/g;

/** The longest name kept, in UTF-16 code units. */
export const MAX_NAME_LENGTH = 80;

/** A name as it is kept and shown: no bidi or other controls, spaces collapsed, at most 80 long; null when nothing is left. */
export function cleanName(name: string | null | undefined): string | null {
  if (name === null || name === undefined) return null;
  const t = name.replace(BIDI_AND_CONTROLS, '').replace(/\s+/g, ' ').trim();
  if (t === '') return null;
  // Never cut a surrogate pair in half.
  let cut = t.slice(0, MAX_NAME_LENGTH);
  if (/[\uD800-\uDBFF]$/.test(cut)) cut = cut.slice(0, -1);
  return cut;
}

/** Whether a name is already clean (what storage must hold). */
export const isCleanName = (name: string): boolean => cleanName(name) === name;
