/**
 * The replay's output written as bytes (src/cli/json-decimal.ts, replay-line.ts, stdout-writer.ts)
 * against JavaScript's own JSON text: the numbers must be byte for byte what `JSON.stringify`
 * gives for the rounded value, and a line what `JSON.stringify` gives for the contract's object
 * (cli-contract.md: keys in its order, t and headings to 3 decimals, the accuracy to 2).
 */
import { closeSync, mkdtempSync, openSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import type { EngineState } from '../../src/core';
import { createEngineState } from '../../src/core/engine-state';
import { MAX_DECIMAL_BYTES, writeRoundedDecimal } from '../../src/cli/json-decimal';
import { writeReplayLine } from '../../src/cli/replay-line';
import { StdoutWriter } from '../../src/cli/stdout-writer';

const decoder = new TextDecoder();
const buf = new Uint8Array(MAX_DECIMAL_BYTES);

/** What the writer writes for v, as text. */
function written(v: number, digits: number): string {
  const end = writeRoundedDecimal(buf, 0, v, digits);
  return decoder.decode(buf.subarray(0, end));
}

/** JSON's text of v rounded to `digits` decimals (JSON.stringify writes NaN and ±Infinity as null). */
function expected(v: number, digits: number): string {
  return JSON.stringify(Math.round(v * 10 ** digits) / 10 ** digits);
}

/** A seeded generator (mulberry32), so a failure names values that can be run again. */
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

/** The values where writer and JSON disagree (empty when they agree on all). */
function mismatches(values: Iterable<number>, digits: number): Array<{ v: number; got: string; want: string }> {
  const bad: Array<{ v: number; got: string; want: string }> = [];
  for (const v of values) {
    const got = written(v, digits),
      want = expected(v, digits);
    if (got !== want && bad.length < 5) bad.push({ v, got, want });
  }
  return bad;
}

describe('a rounded number as JSON bytes', () => {
  it('multiples of 0.001 over ±400 (headings, declinations: all of them within ±5, every 31st beyond), each also nudged half a unit either way, are what JSON.stringify gives', () => {
    const values: number[] = [];
    for (let r = -400_000; r <= 400_000; r += Math.abs(r) < 5000 ? 1 : 31) {
      const v = r / 1000;
      values.push(v, v + 0.0005, v - 0.0005, v + 0.0004999, v - 0.0004999);
    }
    expect(mismatches(values, 3)).toEqual([]);
    expect(mismatches(values, 2)).toEqual([]);
  });

  it('random doubles from 1e-9 to 1e18 (times in ms, big and tiny values, the long path past 2^50), both signs, 0 to 6 decimals', () => {
    const u = rng(19);
    const values: number[] = [];
    for (let i = 0; i < 50_000; i++) values.push((u() < 0.5 ? -1 : 1) * 10 ** (u() * 27 - 9));
    for (let digits = 0; digits <= 6; digits++) expect(mismatches(values, digits), `${digits} decimals`).toEqual([]);
  });

  // (Not beyond 1e302: there v × 10^6 overflows, and the line has always printed Infinity there, not null.)
  it('edge values: zero and negative zero, values that round to zero, the 2^50 boundary, the extremes; null for NaN and ±Infinity', () => {
    const values = [
      0,
      -0,
      0.0004,
      -0.0004,
      0.0005,
      -0.0005,
      0.001,
      -0.001,
      0.1,
      0.25,
      1,
      -1,
      359.9995,
      359.9994999,
      1e-7,
      -1e-7,
      2 ** 50 / 1000,
      2 ** 50 / 1000 - 0.001,
      -(2 ** 50) / 1000,
      2 ** 53,
      1e21,
      -1e21,
      1e300,
      -1e300,
      5e-324,
      Number.MIN_VALUE,
      1.7e12 + 0.123,
      123456789.0125,
    ];
    for (let digits = 0; digits <= 6; digits++) expect(mismatches(values, digits), `${digits} decimals`).toEqual([]);
    expect(written(NaN, 3)).toBe('null');
    expect(written(Infinity, 3)).toBe('null');
    expect(written(-Infinity, 2)).toBe('null');
    expect(written(-0, 3)).toBe('0');
    expect(written(-0.0004, 3)).toBe('0');
  });
});

/** The contract's object for a state, rounded as the contract's lines are, through JSON.stringify. */
function contractLine(s: EngineState, orientation: boolean): string {
  const round = (v: number | null, d: number) => (v === null || !Number.isFinite(v) ? null : Math.round(v * 10 ** d) / 10 ** d);
  const source =
    s.source === 'gnss' ? 'gnss' : orientation ? 'orientation' : s.source === 'magnetometer' || s.source === 'none' ? 'magnetometer' : 'orientation';
  return (
    JSON.stringify({
      t: round(s.tMs, 3),
      heading: round(s.headingDeg, 3),
      magneticHeading: round(s.magneticHeadingDeg, 3),
      declination: round(s.declinationDeg, 3),
      axis: s.axis,
      calibration: orientation ? 'none' : s.calibration,
      accuracyDeg: round(s.accuracyDeg, 2),
      disturbed: s.disturbed,
      source,
    }) + '\n'
  );
}

/** Everything a writer wrote to a file, as text. */
function throughFile(fill: (out: StdoutWriter) => void): string {
  const file = join(mkdtempSync(join(tmpdir(), 'replay-output-')), 'out.jsonl');
  const fd = openSync(file, 'w');
  const out = new StdoutWriter(fd);
  fill(out);
  out.flush();
  closeSync(fd);
  return readFileSync(file, 'utf8');
}

describe('the replay line', () => {
  it("is JSON.stringify's text of the contract's object: headings, none, disturbed, each source, the orientation path, odd names", () => {
    const states: Array<[EngineState, boolean]> = [];
    const u = rng(7);
    for (let i = 0; i < 2000; i++) {
      const s = createEngineState();
      s.tMs = Math.round(u() * 1e9) / 7;
      s.headingDeg = u() < 0.1 ? null : u() * 360;
      s.magneticHeadingDeg = s.headingDeg === null && u() < 0.5 ? null : u() * 360;
      s.declinationDeg = u() < 0.1 ? null : u() * 60 - 30;
      s.accuracyDeg = u() < 0.1 ? null : u() * 180;
      s.axis = u() < 0.5 ? 'screen-up' : 'camera';
      s.calibration = (['none', 'provisional', 'good'] as const)[i % 3];
      s.disturbed = u() < 0.3;
      s.source = (['magnetometer', 'none', 'gnss', 'absolute-orientation', 'webkit'] as const)[i % 5];
      states.push([s, u() < 0.3]);
    }
    // Names the engine never gives (its types say so), which JSON must escape or which are long: written as JSON.stringify writes them all the same.
    for (const odd of ['a"b', 'back\\slash', 'tab\there', 'Ωmega', 'a-name-longer-than-sixteen-units']) {
      const s = createEngineState();
      (s as { axis: string }).axis = odd;
      states.push([s, false]);
    }
    const text = throughFile((out) => {
      for (const [s, o] of states) writeReplayLine(out, s, o);
    });
    expect(text).toBe(states.map(([s, o]) => contractLine(s, o)).join(''));
  });

  it('lines and text crossing the 64 KiB buffer, text with non-ASCII characters, and text longer than the buffer all arrive whole and in order', () => {
    const s = createEngineState();
    s.tMs = 1234.5;
    s.headingDeg = 87.2;
    s.magneticHeadingDeg = 76.9;
    s.declinationDeg = 10.3;
    s.accuracyDeg = 3.5;
    const long = 'Ω≈°'.repeat(30_000) + '\n';
    const parts: string[] = [];
    const text = throughFile((out) => {
      for (let i = 0; i < 3000; i++) {
        s.tMs += 20;
        writeReplayLine(out, s, false);
        parts.push(contractLine(s, false));
        if (i % 700 === 0) {
          out.write(`# ${i} µT\n`);
          parts.push(`# ${i} µT\n`);
        }
        if (i === 1500) {
          out.write(long);
          parts.push(long);
        }
        // Texts whose UTF-8 is twice and more their length, one after another: each must find room for its bytes, not its length.
        if (i === 2000)
          for (let k = 0; k < 5; k++) {
            const t = `${k}:` + 'Ω≈°'.repeat(4000) + '\n';
            out.write(t);
            parts.push(t);
          }
      }
    });
    expect(text).toBe(parts.join(''));
  });
});
