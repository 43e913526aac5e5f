/**
 * Reading trace and calibration files from disk for the command (.trace.json or
 * .trace.json.gz), validated, within limits: the file is read up to a size cap, gzip is
 * recognised by its bytes (not its name) and decompressed up to a ceiling, the text must be
 * UTF-8 (a byte-order mark is allowed, as the page allows it), and the rows are counted before
 * JSON.parse builds them. Every refusal is a BadInput naming the file.
 */
import { gunzipSync } from 'node:zlib';
import { MAX_CALIBRATION_FILE_BYTES, calibrationFromJson, type Trace, readTrace } from '../core';
import { scanTraceJson, scanTraceText } from '../core';
import { isUtf8 } from 'node:buffer';
import { BadInput, printable } from './bad-input';
import { readCapped, sizeText } from './read-capped';

export { BadInput };

/**
 * A trace's JSON text may be this large, plain or once decompressed: 3.6 million rows of one
 * stream (the row limit) take ~130 MB; V8 cannot hold a string over 512 MiB at all.
 */
export const MAX_TRACE_JSON_BYTES = 256 * 1024 * 1024;

const isGzip = (b: Buffer) => b.length >= 2 && b[0] === 0x1f && b[1] === 0x8b;

/** Why `head` (a file's first bytes) cannot begin a JSON object, or null when it can. */
function notJsonObject(head: Buffer, what: string, orGzip = true): string | null {
  let i = head[0] === 0xef && head[1] === 0xbb && head[2] === 0xbf ? 3 : 0;
  while (i < head.length && (head[i] === 0x20 || head[i] === 0x0a || head[i] === 0x0d || head[i] === 0x09)) i++;
  if (i >= head.length || head[i] === 0x7b) return null;
  const c = head[i];
  if (c >= 0x21 && c <= 0x7e) return `${what} must be a JSON object, and this file starts with "${String.fromCharCode(c)}"`;
  return `is ${orGzip ? 'neither JSON nor gzip' : 'not JSON'} (it starts with the bytes ${[...head.subarray(i, i + 4)].map((b) => b.toString(16).padStart(2, '0')).join(' ')})`;
}

function decompress(file: string, bytes: Buffer): Buffer {
  let out: { buffer: Buffer; engine: { bytesWritten: number } };
  try {
    out = gunzipSync(bytes, { maxOutputLength: MAX_TRACE_JSON_BYTES, info: true }) as unknown as typeof out;
  } catch (e) {
    const err = e as NodeJS.ErrnoException;
    if (err.code === 'ERR_BUFFER_TOO_LARGE') throw new BadInput(`${file}: decompresses to more than ${sizeText(MAX_TRACE_JSON_BYTES)}, too large for a trace`);
    if (err.code === 'Z_BUF_ERROR') throw new BadInput(`${file}: the gzip data ends early (a truncated file)`);
    throw new BadInput(`${file}: not valid gzip (${printable(err.message)}; data after the end of the compressed trace is refused too)`);
  }
  // zlib stops quietly at bytes that follow the gzip data (padding, a second file): refused, not ignored.
  if (out.engine.bytesWritten < bytes.length)
    throw new BadInput(`${file}: ${sizeText(bytes.length - out.engine.bytesWritten)} of other data after the end of the gzip data`);
  if (isGzip(out.buffer)) throw new BadInput(`${file}: is gzipped twice; decompress it once (gunzip) and read that`);
  return out.buffer;
}

const utf8 = new TextDecoder('utf-8', { fatal: true });

function decodeText(file: string, bytes: Uint8Array): string {
  try {
    return utf8.decode(bytes); // drops a leading byte-order mark
  } catch {
    throw new BadInput(`${file}: is not UTF-8 text`);
  }
}

function parseJson(file: string, text: string): unknown {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new BadInput(`${file}: not valid JSON (${printable((e as Error).message)})`);
  }
}

/** A trace file's JSON as bytes, plain or gzipped, within the limits. */
function readTraceBytes(file: string): Buffer {
  const bytes = readCapped(file, MAX_TRACE_JSON_BYTES, 'a trace', (head) => (isGzip(head) ? null : notJsonObject(head, 'a trace')));
  if (!isGzip(bytes)) return bytes;
  const plain = decompress(file, bytes);
  const why = notJsonObject(plain.subarray(0, 16), 'a trace');
  if (why) throw new BadInput(`${file}: decompressed, ${why.replace(/^is /, 'it is ')}`);
  return plain;
}

/** The JSON text of a trace file, plain or gzipped, within the limits. */
export function readTraceText(file: string): string {
  return decodeText(file, readTraceBytes(file));
}

/**
 * Reads a trace file (.trace.json or .trace.json.gz), validated. Its streams go from the bytes
 * straight into numbers where the scan follows the text (core/trace-json.ts: no array per row
 * for JSON.parse to build and the collector to copy); anything else, or a text that is not valid,
 * takes the counted JSON.parse path, whose messages name the fault.
 */
export function loadTraceFile(file: string): Trace {
  const bytes = readTraceBytes(file);
  const scanned = isUtf8(bytes) ? scanTraceJson(bytes, (from, to) => checkedPart(file, bytes.toString('utf8', from, to))) : null;
  if (scanned) return readTrace(scanned, file);
  const text = decodeText(file, bytes);
  scanTraceText(text, file);
  return readTrace(parseJson(file, text), file);
}

/** A part of the trace the scan hands to JSON.parse (its metadata, the truth), held to the row and nesting limits first. */
function checkedPart(file: string, text: string): string {
  scanTraceText(text, file);
  return text;
}

/** Reads a JSON file of at most `maxBytes` (a list of points, an index), parsed but not validated. */
export function loadJsonFile(file: string, maxBytes: number, what: string): unknown {
  return parseJson(file, decodeText(file, readCapped(file, maxBytes, what)));
}

/** Reads a calibration file (what `calibrate` writes), validated. */
export function loadCalibrationFile(file: string) {
  const bytes = readCapped(file, MAX_CALIBRATION_FILE_BYTES, 'a calibration', (head) => notJsonObject(head, 'a calibration', false));
  return calibrationFromJson(parseJson(file, decodeText(file, bytes)), file);
}
