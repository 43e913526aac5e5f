/**
 * What the trace reader refuses at read time (issue #20, items 7, 8, 10, 12), each against the
 * documented limit or a physical fact, and what it must keep accepting.
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core/engine';
import { replayTrace } from '../../src/core/replay';
import { MAX_TRACE_ROWS, readTrace, TraceError } from '../../src/core/trace';
import { MAX_TRACE_DEPTH, SCAN_FROM_CHARS, scanTraceText } from '../../src/core/trace-scan';
import { unitProblems } from '../../src/core/trace-units';
import { nodeMagneticModel } from '../../src/node/node-model';
import { loadTraceFile } from '../../src/node/trace-file';

const base = (o: Record<string, unknown> = {}) => ({
  format: 'compass-trace',
  version: 1,
  meta: { recordedAt: '2026-05-01T12:00:00Z' },
  location: { lat: 60.2, lon: 24.9, altKm: 0 },
  magnetometer: [
    [100, -2.4, 9.2, -51.5],
    [200, -2.4, 9.3, -51.5],
  ],
  accelerometer: [[90, 0.4, 1.1, 9.76]],
  ...o,
});
const refused = (json: unknown) => {
  try {
    readTrace(json, 'x.trace.json');
  } catch (e) {
    expect(e).toBeInstanceOf(TraceError);
    return (e as Error).message;
  }
  throw new Error('accepted');
};

describe('numbers, places and dates refused at read time', () => {
  it('1e400 is reported as a number out of range, not as "got null"', () => {
    const msg = refused(JSON.parse(JSON.stringify(base()).replace('[200,', '[1e400,')));
    expect(msg).toMatch(/magnetometer row 1: value 0 is a number out of range/);
    expect(msg).not.toMatch(/null/);
  });

  it('a time the output could not print (|t| ≥ ~1.8e305 makes Infinity at three decimals) is refused, naming stream and row', () => {
    expect(Number.isFinite(Math.round(1e306 * 1000) / 1000)).toBe(false); // the output's own rounding, on that t
    expect(refused(base({ accelerometer: [[-1e306, 0, 0, 9.81]] }))).toMatch(/accelerometer row 0: t must be within ±1000000000000000 ms/);
    expect(refused(base({ truth: { axis: 'screen-up', heading: [[1e306, 10]] } }))).toMatch(/truth\.heading row 0: t must be/);
    // An epoch-millisecond clock (a recorder that used Date.now()) is well within.
    expect(() => readTrace(base({ magnetometer: [[1.7e12, -2.4, 9.2, -51.5]], accelerometer: [[1.7e12, 0, 0, 9.81]] }), 'x')).not.toThrow();
  });

  it('location.altKm 1e6 (beyond any height the magnetic model answers for) is refused with the field named', () => {
    expect(refused(base({ location: { lat: 60, lon: 25, altKm: 1e6 } }))).toMatch(/location\.altKm must be a number of km in \[-10, 1000\]/);
    expect(() => readTrace(base({ location: { lat: 27.99, lon: 86.93, altKm: 8.85 } }), 'everest')).not.toThrow();
  });

  it.each(['-271821-04-20T00:00:00Z', '1969-12-31T23:59:59Z', '2100-01-01T00:00:00Z', 'June 5, 2026', '2026-02-30T00:00:00Z'])(
    'meta.recordedAt %j is refused, naming the field',
    (recordedAt) => {
      expect(refused(base({ meta: { recordedAt } }))).toMatch(/meta\.recordedAt/);
    },
  );
});

describe('the row limit, enforced while reading the text, before JSON.parse builds the rows', () => {
  const rows = (n: number) =>
    `{"format":"compass-trace","version":1,"meta":{"recordedAt":"2026-05-01T12:00:00Z"},"accelerometer":[],"magnetometer":[${'[0,0,0,0],'.repeat(n - 1)}[0,0,0,0]]}`;

  it(`one row over ${MAX_TRACE_ROWS} is refused by the scan, naming the stream; exactly the limit passes it`, () => {
    expect(() => scanTraceText(rows(MAX_TRACE_ROWS + 1), 'big.trace.json')).toThrow(
      /big\.trace\.json: magnetometer: more than the 3600000 rows allowed \(refused while reading/,
    );
    expect(() => scanTraceText(rows(MAX_TRACE_ROWS), 'limit.trace.json')).not.toThrow();
  });

  it('the scan is not fooled by brackets and commas inside strings, nor by escaped quotes', () => {
    const text = JSON.stringify(base({ meta: { recordedAt: '2026-05-01T12:00:00Z', notes: `\\"[${',[]'.repeat(MAX_TRACE_ROWS + 5)}` } }));
    expect(() => scanTraceText(text, 'notes.trace.json')).not.toThrow();
    expect(readTrace(JSON.parse(text), 'notes').magnetometer.rows).toBe(2);
  });

  it(`nesting deeper than ${MAX_TRACE_DEPTH} is refused, and millions of empty arrays outside the streams too`, () => {
    // (Texts under SCAN_FROM_CHARS are not scanned: JSON.parse's memory is bounded by them; this one is padded past it.)
    const pad = `"notes":"${' '.repeat(SCAN_FROM_CHARS)}"`;
    expect(() => scanTraceText(`{${pad},"meta":${'['.repeat(MAX_TRACE_DEPTH + 1)}${']'.repeat(MAX_TRACE_DEPTH + 1)}}`, 'deep')).toThrow(
      /nested more than 64 deep/,
    );
    expect(() => scanTraceText(`{${pad},"meta":${'['.repeat(MAX_TRACE_DEPTH - 1)}${']'.repeat(MAX_TRACE_DEPTH - 1)}}`, 'deep')).not.toThrow();
    const empties = (n: number) => `[${'[],'.repeat(n - 1)}[]]`;
    expect(() => scanTraceText(`{"a":${empties(3_000_000)},"b":${empties(3_000_000)},"c":${empties(1_500_000)}}`, 'empties')).toThrow(
      /more than 7300000 arrays and objects/,
    );
  });
});

describe('geolocation rows without a speed', () => {
  it('are used (the place sets the declination) and not counted as skipped', () => {
    const trace = readTrace(
      base({
        location: undefined,
        geolocation: [
          [50, 60.2, 24.9, 10, null, null],
          [150, 60.2, 24.9, 10, null, null],
        ],
      }),
      'g',
    );
    const model = nodeMagneticModel();
    const engine = new CompassEngine({}, model);
    replayTrace(trace, engine, () => {});
    expect(engine.state.diagnostics.skipped.position).toBe(0);
    expect(engine.state.declinationDeg).toBeCloseTo(model.fieldAt(60.2, 24.9, 0, Date.UTC(2026, 4, 1, 12)).declinationDeg, 6);
    expect(engine.state.headingDeg).not.toBeNull();
  });
});

describe('likely unit errors', () => {
  const scaled = (file: string, stream: 'magnetometer' | 'accelerometer', k: number) => {
    const t = loadTraceFile(file);
    const s = t[stream];
    for (let i = 0; i < s.rows; i++) for (let j = 1; j < 4; j++) s.values[i * 4 + j] *= k;
    return t;
  };
  const recorded = [
    'tests/traces/tyrex/Guillaume_Nexus5_Dist_AR.trace.json.gz',
    'tests/traces/tyrex/Guillaume_iPhone4S_NoDist_AR.trace.json.gz',
    'tests/traces/sunsided/hmc5883l_full_sphere.trace.json.gz',
    'tests/traces/synthetic/espoo-flat-chrome.trace.json',
  ];

  it.each(recorded)('none are claimed for %s (µT and m/s², as recorded or converted)', (file) => {
    expect(unitProblems(loadTraceFile(file))).toEqual([]);
  });

  it("a magnetometer in nT (×1000), one in gauss (the HMC5883L's own unit: µT ÷ 100) and an accelerometer in g (÷ 9.80665) are each named", () => {
    expect(unitProblems(scaled(recorded[0], 'magnetometer', 1000))).toEqual([expect.stringMatching(/magnetometer .*~1000× .*likely nT, not µT/)]);
    expect(unitProblems(scaled(recorded[2], 'magnetometer', 0.01))).toEqual([expect.stringMatching(/magnetometer .*~0\.01× .*likely gauss, not µT/)]);
    expect(unitProblems(scaled(recorded[1], 'accelerometer', 1 / 9.80665))).toEqual([expect.stringMatching(/accelerometer .*likely g, not m\/s²/)]);
  });
});
