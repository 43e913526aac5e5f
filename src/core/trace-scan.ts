/**
 * One pass over a trace's JSON text before it is parsed. `JSON.parse` builds every row of a
 * stream before anyone can count them: ten million rows take gigabytes and half a minute just
 * to be told "too many". This scan counts each array's values, the nesting depth and the
 * number of arrays and objects, and refuses at the first row over a limit, so the memory the
 * parse then needs is bounded by the limits, not by the file.
 */
import { quoted } from './input-error';
import { BACKSLASH, CLOSE_BRACE, CLOSE_BRACKET, COMMA, OPEN_BRACE, OPEN_BRACKET, QUOTE } from './json-chars';
import { MAX_TRACE_ROWS } from './trace-shape';
import { TraceError } from './trace';

/** A trace nests four deep (trace → truth → heading → row); far deeper is no trace. */
export const MAX_TRACE_DEPTH = 64;
/**
 * Arrays and objects in all: the rows two streams at their limit need, and a margin. More
 * cannot fit the read limit as rows of numbers; it is empty rows that would cost ~50 bytes each.
 */
export const MAX_TRACE_CONTAINERS = 2 * MAX_TRACE_ROWS + 100_000;

/** 1 for the characters the scan acts on, by char code. */
const STRUCTURAL = new Uint8Array(128);
for (const c of [QUOTE, OPEN_BRACKET, CLOSE_BRACKET, OPEN_BRACE, CLOSE_BRACE, COMMA]) STRUCTURAL[c] = 1;

/**
 * Below this length no array can hold more than MAX_TRACE_ROWS values (each takes a character
 * and a comma) and JSON.parse's memory is bounded by the text, so the scan is skipped: most
 * traces (a 20-minute walk is ~4 MB) pay nothing for it.
 */
export const SCAN_FROM_CHARS = 2 * MAX_TRACE_ROWS;

/** Throws TraceError when the text holds more rows, nesting or containers than a trace may. */
export function scanTraceText(text: string, file: string): void {
  const n = text.length;
  if (n <= SCAN_FROM_CHARS) return;
  const commas = new Float64Array(MAX_TRACE_DEPTH + 1);
  const isArray = new Uint8Array(MAX_TRACE_DEPTH + 1);
  let depth = 0,
    containers = 0,
    lastKey = '',
    streamKey = '';
  for (let i = 0; i < n; i++) {
    const c = text.charCodeAt(i);
    // Digits, signs, points and blanks are most of a trace: one look-up and on.
    if (c > 127 || STRUCTURAL[c] === 0) continue;
    if (c === QUOTE) {
      let j = i;
      for (;;) {
        j = text.indexOf('"', j + 1);
        if (j < 0) return; // an unterminated string: JSON.parse says so
        let k = j - 1;
        while (text.charCodeAt(k) === BACKSLASH) k--;
        if ((j - 1 - k) % 2 === 0) break;
      }
      // At the top level the last string before an array is that array's key.
      if (depth === 1 && j - i <= 64) lastKey = text.slice(i + 1, j);
      i = j;
    } else if (c === OPEN_BRACKET || c === OPEN_BRACE) {
      if (++depth > MAX_TRACE_DEPTH) throw new TraceError(`${file}: nested more than ${MAX_TRACE_DEPTH} deep; a trace nests four deep`);
      if (++containers > MAX_TRACE_CONTAINERS)
        throw new TraceError(`${file}: more than ${MAX_TRACE_CONTAINERS} arrays and objects; a trace may hold ${MAX_TRACE_ROWS} rows a stream`);
      isArray[depth] = c === OPEN_BRACKET ? 1 : 0;
      commas[depth] = 0;
      if (depth === 2) streamKey = lastKey;
    } else if (c === CLOSE_BRACKET || c === CLOSE_BRACE) {
      if (depth > 0) depth--;
    } else if (c === COMMA && isArray[depth] === 1 && ++commas[depth] >= MAX_TRACE_ROWS) {
      const what = depth === 2 && streamKey ? `${quoted(streamKey).slice(1, -1)}: more than` : 'an array of more than';
      throw new TraceError(`${file}: ${what} the ${MAX_TRACE_ROWS} rows allowed (refused while reading, at character ${i})`);
    }
  }
}
