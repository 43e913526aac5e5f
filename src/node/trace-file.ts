/** Reading trace files from disk for the command (.trace.json or .trace.json.gz), validated. */
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { MAX_CALIBRATION_FILE_BYTES, calibrationFromJson, type Trace, readTrace, InputError } from '../core';

export class BadInput extends InputError {}

function readBytes(file: string): Buffer {
  try {
    return readFileSync(file);
  } catch (e) {
    throw new BadInput(`${file}: cannot read (${(e as NodeJS.ErrnoException).code ?? String(e)})`);
  }
}

function parseJson(file: string, text: string): unknown {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new BadInput(`${file}: not valid JSON (${(e as Error).message})`);
  }
}

/** Reads a trace file (.trace.json or .trace.json.gz), validated. */
export function loadTraceFile(file: string): Trace {
  const bytes = readBytes(file);
  let text: string;
  try {
    text = (file.endsWith('.gz') || (bytes[0] === 0x1f && bytes[1] === 0x8b) ? gunzipSync(bytes) : bytes).toString('utf8');
  } catch (e) {
    throw new BadInput(`${file}: not valid gzip (${(e as Error).message})`);
  }
  return readTrace(parseJson(file, text), file);
}

/** Reads a calibration file (what `calibrate` writes), validated. */
export function loadCalibrationFile(file: string) {
  const text = readBytes(file).toString('utf8');
  if (text.length > MAX_CALIBRATION_FILE_BYTES) throw new BadInput(`${file}: too large for a calibration (${text.length} bytes, at most ${MAX_CALIBRATION_FILE_BYTES})`);
  return calibrationFromJson(parseJson(file, text), file);
}
