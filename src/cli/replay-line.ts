/**
 * The replay's JSON line (../shared/cli-contract.md), one per heading reading, in the contract's
 * key order, written as bytes straight into the output buffer: no string per line, none per
 * number. The bytes are the ones `JSON.stringify` gives for these values, rounded as the contract's
 * lines always were (t and the headings to 3 decimals, the accuracy to 2).
 */
import type { EngineState } from '../core';
import { MAX_DECIMAL_BYTES, writeRoundedDecimal } from './json-decimal';
import type { StdoutWriter } from './stdout-writer';

const ascii = (text: string) => Uint8Array.from(text, (c) => c.charCodeAt(0));
const T = ascii('{"t":');
const HEADING = ascii(',"heading":');
const MAGNETIC_HEADING = ascii(',"magneticHeading":');
const DECLINATION = ascii(',"declination":');
const AXIS = ascii(',"axis":"');
const CALIBRATION = ascii('","calibration":"');
const ACCURACY = ascii('","accuracyDeg":');
const DISTURBED = ascii(',"disturbed":true,"source":"');
const UNDISTURBED = ascii(',"disturbed":false,"source":"');
const END = ascii('"}\n');

/** The longest name (axis, calibration, source) written byte by byte; a longer one, never seen, takes the slow way. */
const MAX_NAME = 16;
const MAX_LINE_BYTES = T.length + HEADING.length + MAGNETIC_HEADING.length + DECLINATION.length + AXIS.length + CALIBRATION.length
  + ACCURACY.length + UNDISTURBED.length + END.length + 5 * MAX_DECIMAL_BYTES + 3 * MAX_NAME;

/** The contract's name for where a heading came from: the raw field, the platform's orientation, or the GNSS course. */
function sourceName(s: EngineState, orientation: boolean): string {
  if (s.source === 'gnss') return 'gnss';
  if (orientation) return 'orientation';
  return s.source === 'magnetometer' || s.source === 'none' ? 'magnetometer' : 'orientation';
}

function copy(buf: Uint8Array, pos: number, b: Uint8Array): number {
  for (let i = 0; i < b.length; i++) buf[pos++] = b[i];
  return pos;
}

/** An ASCII name of at most MAX_NAME units (checked by `plainName` first). */
function copyName(buf: Uint8Array, pos: number, name: string): number {
  for (let i = 0; i < name.length; i++) buf[pos++] = name.charCodeAt(i);
  return pos;
}

/** Whether a name needs nothing but copying its units: ASCII, short, and nothing JSON would escape. */
function plainName(name: string): boolean {
  if (name.length > MAX_NAME) return false;
  for (let i = 0; i < name.length; i++) {
    const c = name.charCodeAt(i);
    if (c < 0x20 || c >= 0x80 || c === 0x22 || c === 0x5c) return false;
  }
  return true;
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
  if (!plainName(s.axis) || !plainName(calibration) || !plainName(source)) {
    out.write(`{"t":${num(tMs, 3)},"heading":${num(s.headingDeg, 3)},"magneticHeading":${num(s.magneticHeadingDeg, 3)},"declination":${num(s.declinationDeg, 3)},"axis":${JSON.stringify(s.axis)},"calibration":${JSON.stringify(calibration)},"accuracyDeg":${num(s.accuracyDeg, 2)},"disturbed":${s.disturbed},"source":${JSON.stringify(source)}}\n`);
    return;
  }
  const buf = out.room(MAX_LINE_BYTES);
  let pos = out.pos;
  pos = copy(buf, pos, T);
  pos = writeRoundedDecimal(buf, pos, tMs, 3);
  pos = copy(buf, pos, HEADING);
  pos = s.headingDeg === null ? writeRoundedDecimal(buf, pos, NaN, 3) : writeRoundedDecimal(buf, pos, s.headingDeg, 3);
  pos = copy(buf, pos, MAGNETIC_HEADING);
  pos = s.magneticHeadingDeg === null ? writeRoundedDecimal(buf, pos, NaN, 3) : writeRoundedDecimal(buf, pos, s.magneticHeadingDeg, 3);
  pos = copy(buf, pos, DECLINATION);
  pos = s.declinationDeg === null ? writeRoundedDecimal(buf, pos, NaN, 3) : writeRoundedDecimal(buf, pos, s.declinationDeg, 3);
  pos = copy(buf, pos, AXIS);
  pos = copyName(buf, pos, s.axis);
  pos = copy(buf, pos, CALIBRATION);
  pos = copyName(buf, pos, calibration);
  pos = copy(buf, pos, ACCURACY);
  pos = s.accuracyDeg === null ? writeRoundedDecimal(buf, pos, NaN, 2) : writeRoundedDecimal(buf, pos, s.accuracyDeg, 2);
  pos = copy(buf, pos, s.disturbed ? DISTURBED : UNDISTURBED);
  pos = copyName(buf, pos, source);
  out.pos = copy(buf, pos, END);
}
