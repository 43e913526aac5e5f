/** Reading trace files from disk for the command (.trace.json or .trace.json.gz), validated. */
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { calibrationFromJson } from '../core/calibration/json';
import { type Trace, readTrace } from '../core/trace';

export class BadInput extends Error {}

/** Reads a trace file (.trace.json or .trace.json.gz), validated. */
export function loadTraceFile(file: string): Trace {
  let bytes: Buffer;
  try {
    bytes = readFileSync(file);
  } catch (e) {
    throw new BadInput(`${file}: cannot read (${(e as NodeJS.ErrnoException).code ?? String(e)})`);
  }
  let text: string;
  try {
    text = (file.endsWith('.gz') || (bytes[0] === 0x1f && bytes[1] === 0x8b) ? gunzipSync(bytes) : bytes).toString('utf8');
  } catch (e) {
    throw new BadInput(`${file}: not valid gzip (${(e as Error).message})`);
  }
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new BadInput(`${file}: not valid JSON (${(e as Error).message})`);
  }
  return readTrace(json, file);
}


/** Reads a calibration file (what `calibrate` writes), validated. */
export function loadCalibrationFile(file: string) {
  let text: string;
  try {
    text = readFileSync(file, 'utf8');
  } catch (e) {
    throw new BadInput(`${file}: cannot read (${(e as NodeJS.ErrnoException).code ?? String(e)})`);
  }
  if (text.length > 65_536) throw new BadInput(`${file}: too large for a calibration (${text.length} bytes)`);
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new BadInput(`${file}: not valid JSON (${(e as Error).message})`);
  }
  return calibrationFromJson(json, file);
}

