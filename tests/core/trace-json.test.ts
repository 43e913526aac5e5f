/**
 * The trace scan (src/core/trace-json.ts) against JSON.parse, the reader it stands in for: the
 * same trace from every file, the same double from every number, the same error from every bad
 * trace, and null (so that JSON.parse names the fault) for every text JSON.parse refuses.
 */
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { gunzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { type Trace, readTrace } from '../../src/core/trace';
import { ScannedRows, scanTraceJson as scanBytes } from '../../src/core/trace-json';

/** The scan as the command runs it: on the text's UTF-8 bytes, with Node's decoder. */
function scanTraceJson(text: string): Record<string, unknown> | null {
  const bytes = Buffer.from(text, 'utf8');
  return scanBytes(bytes, (from, to) => bytes.toString('utf8', from, to));
}

const ROOT = new URL('../../', import.meta.url).pathname;

function traceFiles(dir: string): string[] {
  const out: string[] = [];
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    if (e.isDirectory()) out.push(...traceFiles(p));
    else if (/\.trace\.json(\.gz)?$/.test(e.name)) out.push(p);
  }
  return out.sort();
}

/** Which streams of two traces differ, by shape or by any number's bits (NaN where a null was, -0 apart from 0). */
function differentStreams(a: Trace, b: Trace): string[] {
  const bytes = (s: Trace['magnetometer']) => Buffer.from(s.values.buffer, s.values.byteOffset, s.values.byteLength);
  const names = ['magnetometer', 'accelerometer', 'gyroscope', 'orientation', 'screen', 'geolocation'] as const;
  return names.filter((n) => {
    const x = a[n],
      y = b[n];
    if (!x || !y) return x !== y;
    return x.width !== y.width || x.rows !== y.rows || !bytes(x).equals(bytes(y));
  });
}

/** The recorded traces read here: every synthetic and reference one, and tyrex walks of each phone (the digest replays them all). */
const SCANNED_FILES = /synthetic|sunsided|calib_mag_iPhone5_d3|nexus5_magcal_d1|Jakob_iPhone5_Dist_AR|Guillaume_iPhone4S_Dist_Texting|nexus5_texting_dist/;

/** A seeded generator (mulberry32). */
function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** A small trace whose magnetometer stream holds the given number texts, four to a row. */
function traceText(numbers: string[]): string {
  const rows: string[] = [];
  for (let i = 0; i + 3 < numbers.length; i += 4) rows.push(`[${i},${numbers[i + 1]},${numbers[i + 2]},${numbers[i + 3]}]`);
  return `{"format":"compass-trace","version":1,"meta":{"recordedAt":"2026-05-01T12:00:00Z"},"magnetometer":[${rows.join(',')}],"accelerometer":[[0,0,0,9.81]]}`;
}

describe('the trace scan', () => {
  it("reads recorded and synthetic traces of tests/traces to the same streams, bit for bit, as JSON.parse does, taking its own way for each file's magnetometer and accelerometer", () => {
    const files = traceFiles(join(ROOT, 'tests', 'traces')).filter((f) => SCANNED_FILES.test(f));
    expect(files.length).toBeGreaterThanOrEqual(15);
    for (const file of files) {
      const raw = readFileSync(file);
      const text = (file.endsWith('.gz') ? gunzipSync(raw) : raw).toString('utf8');
      const scanned = scanTraceJson(text);
      expect(scanned, file).not.toBeNull();
      expect(scanned!.magnetometer, file).toBeInstanceOf(ScannedRows);
      expect(scanned!.accelerometer, file).toBeInstanceOf(ScannedRows);
      const parsed = JSON.parse(text) as Record<string, unknown>;
      expect(Object.keys(scanned!), file).toEqual(Object.keys(parsed));
      const a = readTrace(scanned, file),
        b = readTrace(parsed, file);
      expect(differentStreams(a, b), file).toEqual([]);
      expect({ meta: a.meta, location: a.location, truth: a.truth, at: a.recordedAtMs }, file).toEqual({
        meta: b.meta,
        location: b.location,
        truth: b.truth,
        at: b.recordedAtMs,
      });
    }
  });

  it('reads every number to the double JSON.parse gives: shortest forms, fixed and exponent forms, 17 and more digits, zeros, negative zero, out of range', () => {
    const u = rng(20);
    const texts: string[] = [
      '0',
      '-0',
      '0.0',
      '-0.0',
      '1e5',
      '1E5',
      '1e+5',
      '1e-5',
      '-1.5e-300',
      '1e308',
      '1e309',
      '-1e400',
      '5e-324',
      '2e-324',
      '0.1',
      '0.30000000000000004',
      '9007199254740993',
      '123456789012345678901234567890',
      '1.00000000000000000000001',
      '0.000000000000000000000000001',
      '100000000000000000000000',
      '1e22',
      '1e23',
      '1.5e22',
      '999999999999999.9',
    ];
    for (let i = 0; i < 40_000; i++) {
      const v = (u() < 0.5 ? -1 : 1) * 10 ** (u() * 40 - 20) * u();
      texts.push(JSON.stringify(v), v.toFixed(Math.floor(u() * 8)), v.toExponential(Math.floor(u() * 20)), v.toPrecision(1 + Math.floor(u() * 21)));
    }
    const scanned = scanTraceJson(traceText(texts));
    const parsed = JSON.parse(traceText(texts)) as { magnetometer: number[][] };
    expect(scanned).not.toBeNull();
    const rows = scanned!.magnetometer as ScannedRows;
    const mismatches: string[] = [];
    parsed.magnetometer.forEach((row, i) =>
      row.forEach((v, k) => {
        if (!Object.is(v, rows.values[i * 4 + k]) && mismatches.length < 5) mismatches.push(`${texts[i * 4 + k]}: ${rows.values[i * 4 + k]}, not ${v}`);
      }),
    );
    expect(mismatches).toEqual([]);
  });

  it('gives null for every text JSON.parse refuses (so that JSON.parse names the fault)', () => {
    const good = traceText(['0', '1', '2', '3']);
    const bad = [
      good.replace('[[0,1,2,3]]', '[[0,1,2,3],]'),
      good.replace('[[0,1,2,3]]', '[[0,01,2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,1.,2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,.5,2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,+1,2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,NaN,2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,1e,2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,1 2,3]]'),
      good.replace('[[0,1,2,3]]', '[[0,-,2,3]]'),
      good.replace('"meta":{', '"meta":{,'),
      good.replace('"2026-05-01T12:00:00Z"', '"2026-05-01\nT12"'),
      good.replace('"2026-05-01T12:00:00Z"', "'x'"),
      good.replace('"version":1', '"version":1,'),
      good.replace('"version"', 'version'),
      good.replace('"version"', '"ver\nsion"'),
      good + 'x',
      good + ',',
      good.slice(0, -1),
      good.slice(0, -10),
      '[' + good,
      '',
      ' ',
      good.replace('"meta":{"recordedAt":"2026-05-01T12:00:00Z"}', '"meta":{"recordedAt":"a\\qb"}'),
      good.replace('{"format"', '{"format" "compass-trace", "x"'),
    ];
    for (const text of bad) {
      expect(() => JSON.parse(text), text).toThrow();
      expect(scanTraceJson(text), text).toBeNull();
    }
    // A byte-order mark is the one thing JSON.parse refuses that the command reads (as the page
    // does): its decoder drops the mark, and the scan steps over it.
    expect(() => JSON.parse('\ufeff' + good)).toThrow();
    expect(scanTraceJson('\ufeff' + good)).toEqual(scanTraceJson(good));
  });

  it('hands JSON.parse what it does not read as numbers (nulls, strings, ragged rows, escapes in keys and strings) and agrees with it', () => {
    const good = traceText(['0', '1', '2', '3', '4', '5', '6', '7']);
    const others = [
      good.replace('[[0,1,2,3],[4,5,6,7]]', '[[0,null,2,3],[4,5,6,7]]'),
      good.replace('[[0,1,2,3],[4,5,6,7]]', '[[0,1,2,3],[4,5,6]]'),
      good.replace('[[0,1,2,3],[4,5,6,7]]', '[]'),
      good.replace('[[0,1,2,3],[4,5,6,7]]', '[[0,"1",2,3]]'),
      good.replace('[[0,1,2,3],[4,5,6,7]]', '[[0,[1],2,3]]'),
      good.replace('"meta":{"recordedAt":"2026-05-01T12:00:00Z"}', '"meta":{"recordedAt":"2026-05-01T12:00:00Z","notes":"a \\"quoted\\" } ] , note \\\\"}'),
      good.replace('"meta":{"recordedAt":"2026-05-01T12:00:00Z"}', '"meta":{"recordedAt":"2026-05-01T12:00:00Z","notes":"x\\"}"}'),
      good.replace('"version":1', '"version":1,"mëta":"µT, Ω, 北, 🧭","ключ":["ü"]'),
      good.replace('"format"', '"\\u0066ormat"'),
      good.replace('"version":1', '"version":1,"version":1'),
      ` \n\t\r${good.replace(/,/g, ' ,\n ').replace(/:/g, ' : ')}\r\n`,
      good.replace('"version":1', '"version":1,"extra":[{"a":[[[[1]]]]},"]",{"}":"{"}]'),
    ];
    for (const text of others) {
      const parsed = JSON.parse(text) as Record<string, unknown>;
      const scanned = scanTraceJson(text);
      expect(scanned, text).not.toBeNull();
      const plain = Object.fromEntries(Object.entries(scanned!).map(([k, v]) => [k, v instanceof ScannedRows ? chunk(v) : v]));
      expect(plain, text).toEqual(parsed);
      const viaParse = messageOf(() => readTrace(parsed, 'x.trace.json'));
      expect(
        messageOf(() => readTrace(scanned, 'x.trace.json')),
        text,
      ).toBe(viaParse);
      if (viaParse === 'no error') expect(differentStreams(readTrace(scanned, 'x'), readTrace(parsed, 'x')), text).toEqual([]);
    }
    // Not an object at the top (a trace must be one: readTrace says so), and "__proto__", an own key
    // to JSON.parse but not to an assignment: the scan leaves these texts to JSON.parse.
    expect(scanTraceJson(`[${good}]`)).toBeNull();
    expect(scanTraceJson(good.replace('"version":1', '"__proto__":{"x":1},"version":1'))).toBeNull();
  });

  it('a bad trace read through the scan fails with the same message as through JSON.parse', () => {
    const base = () => ({
      format: 'compass-trace',
      version: 1,
      meta: { recordedAt: '2026-05-01T12:00:00Z' },
      magnetometer: [
        [0, 10, 20, -30],
        [100, 10, 20, -30],
      ],
      accelerometer: [
        [0, 0, 0, 9.81],
        [16, 0, 0, 9.81],
      ],
      orientation: [
        [0, 0, 0, 0.3826834, 0.9238795],
        [16, 0, 0, 0.3826834, 0.9238795],
      ],
      screen: [
        [0, 0],
        [50, 90],
      ],
      geolocation: [[0, 60.2, 24.6, 10, 1, 2]],
    });
    const cases: Array<(j: ReturnType<typeof base>) => void> = [
      (j) => {
        j.magnetometer[1][0] = -5;
      },
      (j) => {
        j.orientation[1] = [16, 0, 0, 0.5, 0.5];
      },
      (j) => {
        j.screen[1][1] = 45;
      },
      (j) => {
        j.geolocation[0][1] = 95;
      },
      (j) => {
        j.accelerometer = [
          [0, 0, 0],
          [16, 0, 0],
        ];
      },
      (j) => {
        j.magnetometer = [[0, 1, 2, 3, 4]];
      },
    ];
    const texts = cases.map((mutate) => {
      const j = base();
      mutate(j);
      return JSON.stringify(j);
    });
    texts.push(JSON.stringify(base()).replace('-30]]', '1e999]]'));
    for (const text of texts) {
      const scanned = scanTraceJson(text);
      expect(scanned, text).not.toBeNull();
      const viaParse = messageOf(() => readTrace(JSON.parse(text), 'x.trace.json'));
      expect(viaParse, text).toMatch(/^x\.trace\.json: /);
      expect(
        messageOf(() => readTrace(scanned, 'x.trace.json')),
        text,
      ).toBe(viaParse);
    }
  });
});

/** ScannedRows back to the arrays JSON.parse makes. */
function chunk(r: ScannedRows): number[][] {
  return Array.from({ length: r.rows }, (_, i) => Array.from(r.values.subarray(i * r.width, (i + 1) * r.width)));
}

function messageOf(f: () => unknown): string {
  try {
    f();
  } catch (e) {
    return (e as Error).message;
  }
  return 'no error';
}
