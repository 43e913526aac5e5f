/**
 * A trace's JSON, as UTF-8 bytes, read as `JSON.parse` reads its text, except that a sensor stream (an array of
 * rows of plain numbers, every row as wide) comes back as its numbers in one Float64Array
 * (`ScannedRows`) instead of a JS array per row. A long trace is hundreds of thousands of
 * such rows: as arrays they cost the parse, the garbage collector copying them while they are
 * young, and a copy into Float64Arrays after; read straight into one they cost a scan.
 *
 * It follows only what it can check: any other value is handed to `JSON.parse` whole (a stream
 * with a null, a string or a ragged row included), and a document it cannot follow, or one that
 * is not valid JSON, gives null, so that the caller parses it with `JSON.parse`, which then
 * names the fault. Numbers are read to the same double `JSON.parse` gives (exactly: below).
 * The bytes are read as they are (a character at a time from a decoded string costs a third
 * more, and decoding the whole text first another copy); only what JSON.parse is handed, and a
 * long number, is decoded. Every boundary the scan finds is an ASCII character, so a part decoded
 * alone reads as it does in the decoded whole.
 */

import {
  BACKSLASH,
  CLOSE_BRACE,
  CLOSE_BRACKET,
  COLON,
  COMMA,
  CR,
  DOT,
  LF,
  LOWER_E,
  MINUS,
  NINE,
  OPEN_BRACE,
  OPEN_BRACKET,
  PLUS,
  QUOTE,
  SPACE,
  TAB,
  UPPER_E,
  ZERO,
} from './json-chars';
import { MAX_TRACE_ROWS, TRACE_STREAMS } from './trace-shape';

/** A stream's rows of numbers, flat: row i is values[i*width .. i*width+width). */
export class ScannedRows {
  constructor(
    readonly width: number,
    readonly rows: number,
    readonly values: Float64Array,
  ) {}
}

/** The keys whose value is read as rows of numbers when it is one (trace-format.md's streams). */
const STREAM_KEYS = new Set(Object.keys(TRACE_STREAMS));

/** The powers of ten a double holds exactly (10^22 is the last). */
const EXACT_POW10 = [1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];
/** Below 10^15 every integer is exact in a double (2^53 ≈ 9·10^15). */
const EXACT_MANTISSA = 1e15;

/** The text of bytes [from, to) of the trace, as UTF-8 (the host's decoder: the core has none of its own). */
export type Decode = (from: number, to: number) => string;

/** Thrown inside the scan when the text leaves what it follows; never leaves this file. */
class NotFollowed {}
const NOT_FOLLOWED = new NotFollowed();

/** The number `readNumber` read last (a slot, so that reading one allocates nothing). */
const numberRead = new Float64Array(1);

/** The index of the first character at or after i that is not JSON whitespace. */
function skipSpace(text: Uint8Array, i: number): number {
  for (; i < text.length; i++) {
    const ch = text[i];
    if (ch !== SPACE && ch !== LF && ch !== CR && ch !== TAB) break;
  }
  return i;
}

/**
 * Reads a JSON number starting at i into `numberRead[0]`; returns the index after it, or -1 if
 * there is none. With at most 15 significant digits and a power of ten within ±22, the digits as
 * an integer and the power are both exact, so one multiplication or division, correctly rounded,
 * gives the double nearest the decimal: what JSON.parse gives. Anything longer is read by
 * `Number`, which rounds the same way.
 */
function readNumber(text: Uint8Array, start: number, decode: Decode): number {
  let i = start;
  let ch = text[i];
  const negative = ch === MINUS;
  if (negative) ch = text[++i];
  if (!(ch >= ZERO && ch <= NINE)) return -1;
  let mantissa = 0,
    significant = 0,
    exponent = 0;
  // (A digit after a leading zero, which JSON forbids, ends the number there: what follows is then no separator, and the row is not read.)
  if (ch === ZERO) ch = text[++i];
  else {
    while (ch >= ZERO && ch <= NINE) {
      mantissa = mantissa * 10 + (ch - ZERO);
      significant++;
      ch = text[++i];
    }
  }
  if (ch === DOT) {
    ch = text[++i];
    if (!(ch >= ZERO && ch <= NINE)) return -1;
    while (ch >= ZERO && ch <= NINE) {
      mantissa = mantissa * 10 + (ch - ZERO);
      if (mantissa > 0) significant++;
      exponent--;
      ch = text[++i];
    }
  }
  if (ch === LOWER_E || ch === UPPER_E) {
    ch = text[++i];
    let expNegative = false;
    if (ch === PLUS || ch === MINUS) {
      expNegative = ch === MINUS;
      ch = text[++i];
    }
    if (!(ch >= ZERO && ch <= NINE)) return -1;
    let e = 0;
    while (ch >= ZERO && ch <= NINE) {
      if (e < 100_000) e = e * 10 + (ch - ZERO);
      ch = text[++i];
    }
    exponent += expNegative ? -e : e;
  }
  if (significant <= 15 && mantissa < EXACT_MANTISSA && exponent >= -22 && exponent <= 22) {
    const v = exponent < 0 ? mantissa / EXACT_POW10[-exponent] : mantissa * EXACT_POW10[exponent];
    numberRead[0] = negative ? -v : v;
  } else {
    numberRead[0] = Number(decode(start, i));
  }
  return i;
}

/** Where the scan is: the rows it read and the index after them. */
interface RowsRead {
  rows: ScannedRows | null;
  end: number;
}

/**
 * An array of rows of numbers starting at i, every row as wide (at least one row); `rows` null
 * if the value there is anything else.
 */
function readRows(text: Uint8Array, i: number, out: RowsRead, decode: Decode): void {
  out.rows = null;
  if (text[i] !== OPEN_BRACKET) return;
  i++;
  let values = new Float64Array(4096);
  let n = 0,
    width = -1,
    rows = 0;
  for (;;) {
    i = skipSpace(text, i);
    if (text[i] !== OPEN_BRACKET) return;
    i++;
    let w = 0;
    for (;;) {
      i = readNumber(text, skipSpace(text, i), decode);
      if (i < 0) return;
      if (n === values.length) {
        const grown = new Float64Array(values.length * 2);
        grown.set(values);
        values = grown;
      }
      values[n++] = numberRead[0];
      w++;
      i = skipSpace(text, i);
      const ch = text[i++];
      if (ch === CLOSE_BRACKET) break;
      if (ch !== COMMA) return;
    }
    if (width < 0) width = w;
    else if (w !== width) return;
    // More rows than a stream may hold: not read on (trace-scan.ts refuses it with its message, before JSON.parse would build them).
    if (++rows > MAX_TRACE_ROWS) throw NOT_FOLLOWED;
    i = skipSpace(text, i);
    const ch = text[i++];
    if (ch === CLOSE_BRACKET) break;
    if (ch !== COMMA) return;
  }
  out.rows = new ScannedRows(width, rows, values.slice(0, n));
  out.end = i;
}

/**
 * The index after the JSON value starting at i, for JSON.parse to read: strings skipped whole
 * (escapes included), brackets counted without recursion (a hostile file may nest deeply). Only
 * the extent is found here; whether the value is valid is JSON.parse's to say.
 */
function skipValue(text: Uint8Array, i: number): number {
  let depth = 0;
  for (; i < text.length; i++) {
    const ch = text[i];
    if (ch === QUOTE) {
      for (i++; i < text.length; i++) {
        const s = text[i];
        if (s === BACKSLASH) i++;
        else if (s === QUOTE) break;
      }
      if (depth === 0) return i + 1;
    } else if (ch === OPEN_BRACE || ch === OPEN_BRACKET) depth++;
    else if (ch === CLOSE_BRACE || ch === CLOSE_BRACKET) {
      if (depth === 0) return i; // the end of the object holding the value
      if (--depth === 0) return i + 1;
    } else if (depth === 0 && (ch === COMMA || ch === SPACE || ch === LF || ch === CR || ch === TAB)) return i;
  }
  return i;
}

/**
 * The index after the JSON string (a member's key) starting at i; the key itself goes to
 * `key.text`, through JSON.parse when it holds an escape or a control character.
 */
function readKey(text: Uint8Array, start: number, key: { text: string }, decode: Decode): number {
  if (text[start] !== QUOTE) throw NOT_FOLLOWED;
  let plain = true,
    i = start + 1;
  for (; i < text.length; i++) {
    const ch = text[i];
    if (ch === QUOTE) break;
    if (ch === BACKSLASH) {
      plain = false;
      i++;
    } else if (ch < SPACE) plain = false;
  }
  if (i >= text.length) throw NOT_FOLLOWED;
  key.text = plain ? decode(start + 1, i) : (JSON.parse(decode(start, i + 1)) as string);
  return i + 1;
}

/**
 * The trace's top-level object, its streams as ScannedRows where they are rows of numbers; null
 * when the text is anything this scan does not follow (JSON.parse it then). `text` is the file's
 * UTF-8 bytes, `decode` turns a range of them into a string.
 */
export function scanTraceJson(text: Uint8Array, decode: Decode): Record<string, unknown> | null {
  const out: Record<string, unknown> = {};
  const key = { text: '' };
  const read: RowsRead = { rows: null, end: 0 };
  try {
    // A byte-order mark is allowed (the page allows it).
    let i = skipSpace(text, text[0] === 0xef && text[1] === 0xbb && text[2] === 0xbf ? 3 : 0);
    if (text[i++] !== OPEN_BRACE) return null;
    i = skipSpace(text, i);
    if (text[i] === CLOSE_BRACE) i++;
    else {
      for (;;) {
        i = readKey(text, skipSpace(text, i), key, decode);
        if (key.text === '__proto__') return null; // JSON.parse makes it an own key; an assignment would not
        i = skipSpace(text, i);
        if (text[i++] !== COLON) return null;
        i = skipSpace(text, i);
        if (STREAM_KEYS.has(key.text)) readRows(text, i, read, decode);
        else read.rows = null;
        if (read.rows) {
          out[key.text] = read.rows;
          i = read.end;
        } else {
          const start = i;
          i = skipValue(text, i);
          out[key.text] = JSON.parse(decode(start, i));
        }
        i = skipSpace(text, i);
        const ch = text[i++];
        if (ch === CLOSE_BRACE) break;
        if (ch !== COMMA) return null;
      }
    }
    return skipSpace(text, i) === text.length ? out : null;
  } catch {
    // Not valid JSON (JSON.parse of a part threw), or not a shape this scan follows.
    return null;
  }
}
