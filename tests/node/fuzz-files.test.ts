/**
 * Fuzzing the trace reader and the calibration loader (issue #20, "Done when"): whatever the
 * file holds, the reader either returns a trace or refuses with an InputError in one printable
 * line naming the file; never another error, never a hang. What it accepts, JSON.parse and the
 * documented checks accept too. The command itself, under a memory limit, stays below 512 MB on
 * the hostile files that used to take gigabytes, and exits 2 with one line.
 */
import { spawnSync } from 'node:child_process';
import { closeSync, ftruncateSync, mkdtempSync, openSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { InputError } from '../../src/core/input-error';
import { readTrace } from '../../src/core/trace';
import { loadCalibrationFile, loadTraceFile } from '../../src/node/trace-file';

const ROOT = new URL('../../', import.meta.url).pathname;
const tmp = mkdtempSync(join(tmpdir(), 'compass-fuzz-'));

const GOOD = {
  format: 'compass-trace',
  version: 1,
  meta: { recordedAt: '2026-05-01T12:00:00Z', device: 'Pixel 8' },
  location: { lat: 60.2, lon: 24.9, altKm: 0.02 },
  magnetometer: [
    [100, -2.4, 9.2, -51.5],
    [200, -2.4, 9.3, -51.5],
    [300, -2.5, 9.3, -51.4],
  ],
  accelerometer: [
    [90, 0.4, 1.1, 9.76],
    [190, 0.41, 1.1, 9.75],
  ],
  gyroscope: [[95, 0.01, 0, 0]],
  screen: [[0, 0]],
  geolocation: [[50, 60.2, 24.9, 10, null, null]],
  truth: { axis: 'screen-up', heading: [[0, 11.5]] },
};
const GOOD_TEXT = JSON.stringify(GOOD);
const GOOD_CAL = JSON.stringify({
  solver: '10',
  offset: [10, -5, 40],
  softIron: [
    [1.05, 0.02, 0],
    [0.02, 0.97, 0],
    [0, 0, 0.98],
  ],
  fieldStrength: 49.8,
  fitErrorPercent: 1.1,
  samplesUsed: 200,
  coverage: 0.8,
});

/** A text with a few characters replaced, inserted or cut, at random places. */
const mutated = (text: string) =>
  fc
    .array(
      fc.tuple(
        fc.nat(text.length),
        fc.constantFrom('replace', 'insert', 'cut'),
        fc.constantFrom('[', ']', '{', '}', ',', ':', '"', '-', '0', '9', '1e400', 'null', '\\', '\u0000', '\u202e', 'e', '.', ' ', 'true', '[[]]'),
      ),
      { minLength: 1, maxLength: 6 },
    )
    .map((edits) =>
      edits.reduce(
        (s, [at, how, what]) => (how === 'cut' ? s.slice(0, at) + s.slice(at + 1) : s.slice(0, at) + what + s.slice(at + (how === 'replace' ? 1 : 0))),
        text,
      ),
    );

/** Trace-shaped JSON whose values are anything JSON can hold. */
const shaped = fc
  .record(
    {
      // Mostly valid where a refusal would hide the rest, so the streams' checks are reached too.
      format: fc.oneof({ weight: 8, arbitrary: fc.constant('compass-trace') }, fc.jsonValue()),
      version: fc.oneof({ weight: 8, arbitrary: fc.constant(1) }, fc.jsonValue()),
      meta: fc.oneof(
        { weight: 6, arbitrary: fc.constant(GOOD.meta) },
        fc.record({
          recordedAt: fc.oneof(
            fc.string(),
            fc.date({ noInvalidDate: true }).map((d) => d.toISOString()),
          ),
        }),
        fc.jsonValue(),
      ),
      location: fc.oneof(fc.constant(undefined), fc.record({ lat: fc.double(), lon: fc.double(), altKm: fc.double() }), fc.jsonValue()),
      magnetometer: fc.oneof(
        fc.array(fc.oneof({ weight: 4, arbitrary: fc.array(fc.oneof(fc.double(), fc.integer(), fc.constant(null)), { maxLength: 6 }) }, fc.jsonValue()), {
          maxLength: 8,
        }),
        fc.jsonValue(),
      ),
      accelerometer: fc.oneof(fc.array(fc.tuple(fc.double(), fc.double(), fc.double(), fc.double())), fc.jsonValue()),
      geolocation: fc.oneof(
        fc.constant(undefined),
        fc.array(fc.tuple(fc.double(), fc.double(), fc.double(), fc.double(), fc.oneof(fc.double(), fc.constant(null)), fc.constant(null))),
      ),
    },
    { requiredKeys: ['format', 'version', 'meta', 'magnetometer', 'accelerometer'] },
  )
  .map((o) => JSON.stringify(o).replace(/"__proto__"/g, '"proto"'));

const anyTraceBytes = fc.oneof(
  fc.uint8Array({ maxLength: 300 }).map((b) => Buffer.from(b)),
  mutated(GOOD_TEXT).map((s) => Buffer.from(s)),
  shaped.map((s) => Buffer.from(s)),
  fc.jsonValue().map((v) => Buffer.from(JSON.stringify(v) ?? 'null')),
  fc.oneof(mutated(GOOD_TEXT), shaped).map((s) => gzipSync(s)),
  fc
    .tuple(fc.constantFrom(gzipSync(GOOD_TEXT)), fc.nat(40), fc.uint8Array({ maxLength: 8 }))
    .map(([gz, at, junk]) => Buffer.concat([gz.subarray(0, Math.min(at, gz.length)), Buffer.from(junk), gz.subarray(Math.min(at, gz.length) + junk.length)])),
);

let n = 0;
/** What reading `bytes` as a file gives: the value, or the refusal's message (checked to be one printable line naming the file). */
function read<T>(load: (f: string) => T, bytes: Buffer): { ok: T } | { refused: string } {
  const f = join(tmp, `f${n++}.trace.json`);
  writeFileSync(f, bytes);
  try {
    return { ok: load(f) };
  } catch (e) {
    if (!(e instanceof InputError)) throw new Error(`not an InputError: ${(e as Error)?.stack ?? String(e)}`);
    expect(e.message.startsWith(`${f}: `)).toBe(true);
    expect(e.message).not.toMatch(/[\u0000-\u001f\u007f\u202a-\u202e\u2066-\u2069]/);
    return { refused: e.message };
  }
}

describe('fuzz: the trace reader', () => {
  it('any bytes: a trace or one printable line, never another error; and what it takes, JSON.parse and readTrace take alike', () => {
    fc.assert(
      fc.property(anyTraceBytes, (bytes) => {
        const r = read(loadTraceFile, bytes);
        if (bytes[0] === 0x1f && bytes[1] === 0x8b) return;
        const text = bytes.toString('utf8').replace(/^\ufeff/, '');
        let parsed: unknown,
          parses = true;
        try {
          parsed = JSON.parse(text);
        } catch {
          parses = false;
        }
        if ('ok' in r) {
          expect(parses).toBe(true);
          const direct = readTrace(parsed, 'direct');
          expect(Array.from(r.ok.magnetometer.values)).toEqual(Array.from(direct.magnetometer.values));
          expect(Array.from(r.ok.accelerometer.values)).toEqual(Array.from(direct.accelerometer.values));
        } else if (!parses) {
          expect(r.refused).toBeTruthy();
        }
      }),
      { numRuns: 2000 },
    );
  });
});

describe('fuzz: the calibration loader', () => {
  const calShaped = fc
    .record({
      solver: fc.oneof({ weight: 4, arbitrary: fc.constantFrom('4', '7', '10', 10) }, fc.jsonValue()),
      offset: fc.oneof(
        {
          weight: 4,
          arbitrary: fc.tuple(
            fc.double({ min: -500, max: 500, noNaN: true }),
            fc.double({ min: -500, max: 500, noNaN: true }),
            fc.double({ min: -500, max: 500, noNaN: true }),
          ),
        },
        fc.tuple(fc.double(), fc.double(), fc.double()),
        fc.jsonValue(),
      ),
      // Symmetric matrices near the identity (where the sound and the unsound meet), and anywhere.
      softIron: fc.oneof(
        {
          weight: 4,
          arbitrary: fc
            .array(fc.double({ min: -1.5, max: 1.5, noNaN: true }), { minLength: 9, maxLength: 9 })
            .map((d) => [0, 1, 2].map((i) => [0, 1, 2].map((j) => (i === j ? 1 : 0) + d[Math.min(i, j) * 3 + Math.max(i, j)]))),
        },
        fc
          .array(fc.array(fc.double({ min: -6, max: 6, noNaN: true }), { minLength: 3, maxLength: 3 }), { minLength: 3, maxLength: 3 })
          .map((w) => w.map((row, i) => row.map((v, j) => (j < i ? w[j][i] : v)))),
        fc.jsonValue(),
      ),
      fieldStrength: fc.oneof({ weight: 4, arbitrary: fc.double({ min: 20, max: 70 }) }, fc.jsonValue()),
      fitErrorPercent: fc.oneof({ weight: 4, arbitrary: fc.double({ min: 0, max: 10 }) }, fc.jsonValue()),
    })
    .map((o) => Buffer.from(JSON.stringify(o)));

  it("any bytes: a calibration or one printable line; an accepted soft iron keeps the field's handedness and stretches no direction over 4× another", () => {
    fc.assert(
      fc.property(
        fc.oneof(
          calShaped,
          mutated(GOOD_CAL).map((s) => Buffer.from(s)),
          fc.uint8Array({ maxLength: 200 }).map((b) => Buffer.from(b)),
        ),
        fc.array(
          fc.tuple(fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true })),
          { minLength: 2, maxLength: 6 },
        ),
        (bytes, dirs) => {
          const r = read(loadCalibrationFile, bytes);
          if (!('ok' in r)) return;
          const w = r.ok.softIron;
          const len = ([x, y, z]: number[]) =>
            Math.hypot(w[0] * x + w[1] * y + w[2] * z, w[3] * x + w[4] * y + w[5] * z, w[6] * x + w[7] * y + w[8] * z) / Math.hypot(x, y, z);
          const gains = dirs.filter((d) => Math.hypot(...d) > 1e-3).map(len);
          if (gains.length >= 2) expect(Math.max(...gains) / Math.min(...gains)).toBeLessThanOrEqual(4 + 1e-9);
          const det = w[0] * (w[4] * w[8] - w[5] * w[7]) - w[1] * (w[3] * w[8] - w[5] * w[6]) + w[2] * (w[3] * w[7] - w[4] * w[6]);
          expect(det).toBeGreaterThan(0); // a mirror (det < 0) or a flattening (det 0) is never taken
        },
      ),
      { numRuns: 1000 },
    );
  });
});

describe('the command under a memory limit, on the files that used to take gigabytes', () => {
  // The child reports its own peak resident memory on fd 3 as it exits.
  const probe = join(tmp, 'max-rss.mjs');
  writeFileSync(
    probe,
    "import { writeSync } from 'node:fs';\nprocess.on('exit', () => { try { writeSync(3, String(process.resourceUsage().maxRSS)); } catch {} });\n",
  );

  function underLimit(args: string[]): { code: number | null; stderr: string; maxRssMb: number; seconds: number } {
    const t0 = Date.now();
    const r = spawnSync(process.execPath, ['--max-old-space-size=384', '--import', probe, 'bin/compass.mjs', ...args], {
      cwd: ROOT,
      encoding: 'utf8',
      stdio: ['ignore', 'pipe', 'pipe', 'pipe'],
      timeout: 60_000,
    });
    return { code: r.status, stderr: r.stderr, maxRssMb: Number(r.output[3]) / 1024, seconds: (Date.now() - t0) / 1000 };
  }

  it('each ends with exit 2, one line, under 512 MB', () => {
    const sparse = join(tmp, 'sparse-600mb.trace.json');
    const fd = openSync(sparse, 'w');
    ftruncateSync(fd, 600e6);
    closeSync(fd);
    const bomb = join(tmp, 'bomb.trace.json.gz');
    const zeros = gzipSync(Buffer.alloc(1 << 20));
    writeFileSync(bomb, Buffer.concat(Array.from({ length: 400 }, () => zeros)));
    // 10⁷ rows in ~100 KB: gzip members concatenated are one stream.
    const rows = join(tmp, 'ten-million-rows.trace.json.gz');
    const million = gzipSync('[0,0,0,0],'.repeat(1_000_000));
    writeFileSync(
      rows,
      Buffer.concat([
        gzipSync('{"format":"compass-trace","version":1,"meta":{"recordedAt":"2026-05-01T12:00:00Z"},"accelerometer":[],"magnetometer":['),
        ...Array.from({ length: 10 }, () => million),
        gzipSync('[0,0,0,0]]}'),
      ]),
    );
    const deep = join(tmp, 'deep.trace.json');
    writeFileSync(deep, `{"meta":${'['.repeat(4_000_000)}${']'.repeat(4_000_000)}}`);
    const random = fc.sample(anyTraceBytes, { numRuns: 3, seed: 20 }).map((b, i) => {
      const f = join(tmp, `random-${i}.trace.json`);
      writeFileSync(f, b);
      return f;
    });
    const cases: Array<[string[], RegExp]> = [
      [['replay', '/dev/zero'], /neither JSON nor gzip/],
      [['replay', 'tests/traces/synthetic/espoo-flat-chrome.trace.json', '--calibration', '/dev/zero'], /is not JSON/],
      [['replay', sparse], /600 MB is too large for a trace/],
      [['replay', bomb], /decompresses to more than 268 MB/],
      [['replay', rows], /magnetometer: more than the 3600000 rows allowed/],
      [['replay', deep], /nested more than 64 deep/],
      ...random.map((f): [string[], RegExp] => [['replay', f], /./]),
    ];
    for (const [args, msg] of cases) {
      const r = underLimit(args);
      const what = `compass ${args.join(' ')}`;
      console.log(`${what.replace(tmp + '/', '')}: exit ${r.code}, ${r.maxRssMb.toFixed(0)} MB peak, ${r.seconds.toFixed(1)} s`);
      if (args[1].includes('random-') && r.code === 0) continue; // a random sample may be a valid trace
      expect.soft(r.code, `${what}: ${r.stderr}`).toBe(2);
      expect.soft(r.stderr.trimEnd().split('\n'), what).toHaveLength(1);
      expect.soft(r.stderr, what).toMatch(msg);
      expect.soft(r.maxRssMb, what).toBeLessThan(512);
    }
  }, 600_000);
});
