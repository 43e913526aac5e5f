/**
 * Reading files for the command within limits (issue #20, items 7 and 12): every refusal is an
 * InputError naming the file in one printable line, read no further than needed.
 */
import { execFileSync, spawn } from 'node:child_process';
import { closeSync, ftruncateSync, mkdirSync, mkdtempSync, openSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { InputError } from '../../src/core/input-error';
import { loadCalibrationFile, loadTraceFile, MAX_TRACE_JSON_BYTES } from '../../src/node/trace-file';

const tmp = mkdtempSync(join(tmpdir(), 'compass-files-'));
const put = (name: string, data: string | Buffer) => {
  const f = join(tmp, name);
  writeFileSync(f, data);
  return f;
};
const trace = JSON.stringify({
  format: 'compass-trace',
  version: 1,
  meta: { recordedAt: '2026-05-01T12:00:00Z' },
  location: { lat: 60.2, lon: 24.9, altKm: 0 },
  magnetometer: [
    [100, -2.4, 9.2, -51.5],
    [200, -2.4, 9.3, -51.5],
  ],
  accelerometer: [[90, 0.4, 1.1, 9.76]],
});

/** The message of the InputError `read` throws; fails if it throws anything else or nothing. */
function refusal(read: () => unknown): string {
  try {
    read();
  } catch (e) {
    expect(e).toBeInstanceOf(InputError);
    const msg = (e as Error).message;
    expect(msg).not.toMatch(/\n/);
    expect(msg.replace(tmp, '')).toMatch(/^[\x20-\x7e\u00a0-\u024f\u2010-\u2030\u00d7\u00b5\u00b2\u2212…]*$/); // printable: no binary bytes
    return msg.replace(tmp + '/', '');
  }
  throw new Error('accepted');
}

describe('trace files', () => {
  it('a UTF-8 byte-order mark is accepted, plain and gzipped, as the page accepts it', () => {
    expect(loadTraceFile(put('bom.trace.json', '\ufeff' + trace)).magnetometer.rows).toBe(2);
    expect(loadTraceFile(put('bom.trace.json.gz', gzipSync('\ufeff' + trace))).magnetometer.rows).toBe(2);
  });

  it('/dev/zero is refused at its first bytes, as neither JSON nor gzip', () => {
    expect(refusal(() => loadTraceFile('/dev/zero'))).toBe('/dev/zero: is neither JSON nor gzip (it starts with the bytes 00 00 00 00)');
  });

  it('a 600 MB plain file is refused by its size before it is read, and not called gzip', () => {
    const f = join(tmp, 'big.trace.json');
    const fd = openSync(f, 'w');
    ftruncateSync(fd, 600e6); // sparse: costs no disk
    closeSync(fd);
    const msg = refusal(() => loadTraceFile(f));
    expect(msg).toBe(`big.trace.json: 600 MB is too large for a trace (at most ${Math.round(MAX_TRACE_JSON_BYTES / 1e6)} MB)`);
    expect(msg).not.toMatch(/gzip/);
  });

  it('a gzip bomb (a few KB that inflate past the ceiling) is refused at the ceiling', () => {
    // Gzip members concatenated make one valid stream: 300 × 1 MB of zeros from ~300 KB.
    const member = gzipSync(Buffer.alloc(1 << 20));
    const f = put('bomb.trace.json.gz', Buffer.concat(Array.from({ length: 300 }, () => member)));
    expect(refusal(() => loadTraceFile(f))).toBe(
      `bomb.trace.json.gz: decompresses to more than ${Math.round(MAX_TRACE_JSON_BYTES / 1e6)} MB, too large for a trace`,
    );
  });

  it('a doubly gzipped file is named as such, without binary bytes in the message', () => {
    expect(refusal(() => loadTraceFile(put('twice.trace.json.gz', gzipSync(gzipSync(trace)))))).toBe(
      'twice.trace.json.gz: is gzipped twice; decompress it once (gunzip) and read that',
    );
  });

  it('junk after the gzip data is refused, not ignored: other bytes, and zero padding', () => {
    expect(refusal(() => loadTraceFile(put('junk.trace.json.gz', Buffer.concat([gzipSync(trace), Buffer.from('JUNK')]))))).toMatch(
      /^junk\.trace\.json\.gz: not valid gzip/,
    );
    expect(refusal(() => loadTraceFile(put('pad.trace.json.gz', Buffer.concat([gzipSync(trace), Buffer.alloc(100)]))))).toBe(
      'pad.trace.json.gz: 100 bytes of other data after the end of the gzip data',
    );
  });

  it('a truncated gzip file, a gzip file of binary, bytes that are not UTF-8 and a JSON list are each told apart', () => {
    const gz = gzipSync(trace);
    expect(refusal(() => loadTraceFile(put('cut.trace.json.gz', gz.subarray(0, gz.length - 10))))).toBe(
      'cut.trace.json.gz: the gzip data ends early (a truncated file)',
    );
    expect(refusal(() => loadTraceFile(put('bin.trace.json.gz', gzipSync(Buffer.from([0, 1, 2, 3, 0xff])))))).toBe(
      'bin.trace.json.gz: decompressed, it is neither JSON nor gzip (it starts with the bytes 00 01 02 03)',
    );
    expect(refusal(() => loadTraceFile(put('latin1.trace.json', Buffer.from(trace.replace('"meta":{', '"meta":{"device":"Caf\xe9",'), 'latin1'))))).toBe(
      'latin1.trace.json: is not UTF-8 text',
    );
    expect(refusal(() => loadTraceFile(put('list.trace.json', '[1, 2]')))).toBe(
      'list.trace.json: a trace must be a JSON object, and this file starts with "["',
    );
  });

  it('control and direction characters from the file never reach the message raw', () => {
    const msg = refusal(() => loadTraceFile(put('ctl.trace.json', '{"a": \u0007\u202e}'))); // V8 quotes the text near the error
    expect(msg).toMatch(/^ctl\.trace\.json: not valid JSON/);
    expect(msg).not.toMatch(/[\u0007\u202e]/);
  });

  it('a directory and a missing file are one line each, with the reason in words', () => {
    mkdirSync(join(tmp, 'dir.trace.json'));
    expect(refusal(() => loadTraceFile(join(tmp, 'dir.trace.json')))).toBe('dir.trace.json: is a directory, not a trace');
    expect(refusal(() => loadTraceFile(join(tmp, 'nowhere.trace.json')))).toBe('nowhere.trace.json: cannot read (no such file or directory, ENOENT)');
  });
});

describe('calibration files', () => {
  it('/dev/zero is refused at its first bytes', () => {
    expect(refusal(() => loadCalibrationFile('/dev/zero'))).toBe('/dev/zero: is not JSON (it starts with the bytes 00 00 00 00)');
  });

  it('an endless stream that looks like JSON (a FIFO: no size to check first) is read no further than 16 KB', () => {
    const fifo = join(tmp, 'endless.json');
    execFileSync('mkfifo', [fifo]);
    const writer = spawn('sh', ['-c', `yes '{' > '${fifo}'`], { stdio: 'ignore' });
    try {
      expect(refusal(() => loadCalibrationFile(fifo))).toBe('endless.json: more than 16 KB, too large for a calibration');
    } finally {
      writer.kill();
    }
  });

  it('a regular file over 16 KB is refused by its size, unread', () => {
    expect(refusal(() => loadCalibrationFile(put('spaces.json', ' '.repeat(100_000))))).toBe(
      'spaces.json: 100 KB is too large for a calibration (at most 16 KB)',
    );
  });

  it('a value quoted from the file has its direction override escaped (found by the fuzz test)', () => {
    expect(refusal(() => loadCalibrationFile(put('rlo.json', JSON.stringify({ solver: '\u202e01' }))))).toBe(
      'rlo.json: solver must be "4", "7" or "10", got "\\u202e01"',
    );
  });

  it('a good calibration with a byte-order mark is read', () => {
    const good = {
      solver: '10',
      offset: [10, -5, 40],
      softIron: [
        [1.05, 0.02, 0],
        [0.02, 0.97, 0],
        [0, 0, 0.98],
      ],
      fieldStrength: 49.8,
      fitErrorPercent: 1.1,
    };
    expect(loadCalibrationFile(put('good.json', '\ufeff' + JSON.stringify(good))).fieldStrengthUt).toBe(49.8);
    expect(readFileSync(join(tmp, 'good.json'))[0]).toBe(0xef);
  });
});
