/**
 * The replay's JSON line (../shared/cli-contract.md), one per heading reading, in the contract's
 * key order, written as bytes straight into the output buffer: no string per line, none per
 * number. The bytes are the ones `JSON.stringify` gives for these values, rounded as the contract's
 * lines always were (t and the headings to 3 decimals, the accuracy to 2).
 */
import type { EngineState } from '../core';
import { MAX_DECIMAL_BYTES, writeRoundedDecimal } from './json-decimal';
import type { StdoutWriter } from './stdout-writer';

/** Bytes written often, kept as 4-byte little-endian words and the bytes left over: four bytes a store instead of one. */
interface Piece {
  bytes: Uint8Array;
  words: Uint32Array;
}

function piece(text: string): Piece {
  const bytes = Uint8Array.from(text, (c) => c.charCodeAt(0));
  const words = new Uint32Array(bytes.length >> 2);
  const view = new DataView(bytes.buffer);
  for (let k = 0; k < words.length; k++) words[k] = view.getUint32(4 * k, true);
  return { bytes, words };
}

const T = piece('{"t":');
const HEADING = piece(',"heading":');
const MAGNETIC_HEADING = piece(',"magneticHeading":');
const DECLINATION = piece(',"declination":');
const AXIS = piece(',"axis":"');
const CALIBRATION = piece('","calibration":"');
const ACCURACY = piece('","accuracyDeg":');
const DISTURBED = piece(',"disturbed":true,"source":"');
const UNDISTURBED = piece(',"disturbed":false,"source":"');
const END = piece('"}\n');

/** A name (axis, calibration, source) longer than this takes the slow way; the longest is 12. */
const MAX_NAME = 16;
const MAX_LINE_BYTES =
  [T, HEADING, MAGNETIC_HEADING, DECLINATION, AXIS, CALIBRATION, ACCURACY, UNDISTURBED, END].reduce((n, p) => n + p.bytes.length, 0) +
  5 * MAX_DECIMAL_BYTES +
  3 * MAX_NAME;

/** The names seen so far as pieces, or null for one that needs JSON's escapes (never seen: the slow way writes it). */
const names = new Map<string, Piece | null>();

function namePiece(name: string): Piece | null {
  let p = names.get(name);
  if (p === undefined) {
    let plain = name.length <= MAX_NAME;
    for (let i = 0; i < name.length; i++) {
      const c = name.charCodeAt(i);
      if (c < 0x20 || c >= 0x80 || c === 0x22 || c === 0x5c) plain = false;
    }
    p = plain ? piece(name) : null;
    names.set(name, p);
  }
  return p;
}

function copy(view: DataView, buf: Uint8Array, pos: number, p: Piece): number {
  const words = p.words,
    bytes = p.bytes;
  let k = 0;
  for (; k < words.length; k++) view.setUint32(pos + 4 * k, words[k], true);
  pos += 4 * k;
  for (let i = 4 * k; i < bytes.length; i++) buf[pos++] = bytes[i];
  return pos;
}

/** The contract's name for where a heading came from: the raw field, the platform's orientation, or the GNSS course. */
function sourceName(s: EngineState, orientation: boolean): string {
  if (s.source === 'gnss') return 'gnss';
  if (orientation) return 'orientation';
  return s.source === 'magnetometer' || s.source === 'none' ? 'magnetometer' : 'orientation';
}

/** Rounded as the line rounds it, in JavaScript's own text (the slow way, for names that are not plain). */
function num(v: number | null, digits: number): string {
  if (v === null || !Number.isFinite(v)) return 'null';
  const f = 10 ** digits;
  return String(Math.round(v * f) / f);
}

/**
 * One line for the state after a heading reading (a magnetometer reading, or an orientation row
 * with `--source orientation`). The orientation path uses no magnetometer calibration:
 * `calibration` is "none" there.
 */
/** `tMs`: the row's own time (a refused row's state still holds the last used one). */
export function writeReplayLine(out: StdoutWriter, s: EngineState, orientation: boolean, tMs = s.tMs): void {
  const calibration = orientation ? 'none' : s.calibration;
  const source = sourceName(s, orientation);
  const axisName = namePiece(s.axis),
    calibrationName = namePiece(calibration),
    sourceNamed = namePiece(source);
  if (!axisName || !calibrationName || !sourceNamed) {
    out.write(
      `{"t":${num(tMs, 3)},"heading":${num(s.headingDeg, 3)},"magneticHeading":${num(s.magneticHeadingDeg, 3)},"declination":${num(s.declinationDeg, 3)},"axis":${JSON.stringify(s.axis)},"calibration":${JSON.stringify(calibration)},"accuracyDeg":${num(s.accuracyDeg, 2)},"disturbed":${s.disturbed},"source":${JSON.stringify(source)}}\n`,
    );
    return;
  }
  const buf = out.room(MAX_LINE_BYTES),
    view = out.view;
  let pos = out.pos;
  pos = copy(view, buf, pos, T);
  pos = writeRoundedDecimal(buf, pos, tMs, 3);
  pos = copy(view, buf, pos, HEADING);
  pos = s.headingDeg === null ? writeRoundedDecimal(buf, pos, NaN, 3) : writeRoundedDecimal(buf, pos, s.headingDeg, 3);
  pos = copy(view, buf, pos, MAGNETIC_HEADING);
  pos = s.magneticHeadingDeg === null ? writeRoundedDecimal(buf, pos, NaN, 3) : writeRoundedDecimal(buf, pos, s.magneticHeadingDeg, 3);
  pos = copy(view, buf, pos, DECLINATION);
  pos = s.declinationDeg === null ? writeRoundedDecimal(buf, pos, NaN, 3) : writeRoundedDecimal(buf, pos, s.declinationDeg, 3);
  pos = copy(view, buf, pos, AXIS);
  pos = copy(view, buf, pos, axisName);
  pos = copy(view, buf, pos, CALIBRATION);
  pos = copy(view, buf, pos, calibrationName);
  pos = copy(view, buf, pos, ACCURACY);
  pos = s.accuracyDeg === null ? writeRoundedDecimal(buf, pos, NaN, 2) : writeRoundedDecimal(buf, pos, s.accuracyDeg, 2);
  pos = copy(view, buf, pos, s.disturbed ? DISTURBED : UNDISTURBED);
  pos = copy(view, buf, pos, sourceNamed);
  out.pos = copy(view, buf, pos, END);
}
