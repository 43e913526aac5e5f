/**
 * Property-based tests (fast-check): whatever arrives, per-reading code never throws, never
 * gives NaN, and headings are in [0, 360) or null; bad files get a clear error of the right kind.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { CompassEngine, type EngineState } from '../../src/core/engine';
import { createHeadingFilter, updateHeadingFilter } from '../../src/core/heading-filter';
import { fit4, fit7, fit10 } from '../../src/core/calibration/fit';
import { Calibrator } from '../../src/core/calibration/calibrator';
import { CalibrationFileError, calibrationFromJson } from '../../src/core/calibration/json';
import { TraceError, readTrace } from '../../src/core/trace';
import { createWorkerState, handle } from '../../src/worker/handle';
import { READING_STRIDE } from '../../src/protocol/messages';
import { nodeMagneticModel } from '../../src/node/node-model';
import { attitude, headingError, readings, referenceDevice, trueHeadingOf, worldField } from '../../src/sim/scenario';

const model = nodeMagneticModel();
const RUNS = Number(process.env.FC_RUNS ?? 200);

/** Any double, the hostile ones included. */
const anyNumber = fc.oneof(
  fc.double(),
  fc.constant(NaN),
  fc.constant(Infinity),
  fc.constant(-Infinity),
  fc.constant(0),
  fc.constant(-0),
  fc.constant(1e308),
  fc.constant(-1e308),
  fc.constant(5e-324),
  fc.double({ min: -100, max: 100, noNaN: true }),
);

type Op = { kind: number; dt: number; v: [number, number, number, number] };
const op: fc.Arbitrary<Op> = fc.record({
  kind: fc.integer({ min: 0, max: 9 }),
  dt: fc.oneof(fc.double({ min: -50, max: 200, noNaN: true }), anyNumber),
  v: fc.tuple(anyNumber, anyNumber, anyNumber, anyNumber),
});

function apply(e: CompassEngine, t: number, o: Op): void {
  const [a, b, c, d] = o.v;
  switch (o.kind) {
    case 0:
      e.magnetometer(t, a, b, c);
      break;
    case 1:
      e.accelerometer(t, a, b, c);
      break;
    case 2:
      e.gyroscope(t, a, b, c);
      break;
    case 3:
      e.screen(t, a);
      break;
    case 4:
      e.position(a, b, c, d);
      break;
    case 5:
      e.orientationQuaternion(t, a, b, c, d, 'absolute-orientation');
      break;
    case 6:
      e.orientationAngles(t, a, b, c);
      break;
    case 7:
      e.compassHeading(t, a, b);
      break;
    case 8:
      e.course(t, a, b);
      break;
    default:
      e.setManualDeclination(a);
      break;
  }
}

function checkState(s: EngineState): void {
  for (const h of [s.headingDeg, s.magneticHeadingDeg]) {
    if (h !== null) {
      expect(Number.isFinite(h)).toBe(true);
      expect(h).toBeGreaterThanOrEqual(0);
      expect(h).toBeLessThan(360);
    }
  }
  if (s.accuracyDeg !== null) {
    expect(Number.isFinite(s.accuracyDeg)).toBe(true);
    expect(s.accuracyDeg).toBeGreaterThanOrEqual(0);
  }
  if (s.declinationDeg !== null) expect(Number.isFinite(s.declinationDeg)).toBe(true);
  for (const v of [s.fieldUt, s.dipDeg, s.tiltDeg, s.calibrationCoverage]) expect(Number.isNaN(v)).toBe(false);
  if (s.headingDeg !== null && s.source !== 'gnss') expect(s.magneticHeadingDeg).not.toBeNull();
}

describe('properties', () => {
  it('the engine: random and corrupt readings in any order never throw, never give NaN, headings in [0, 360) or null', () => {
    fc.assert(
      fc.property(fc.array(op, { maxLength: 300 }), fc.boolean(), (ops, fusion) => {
        const e = new CompassEngine({ gyroFusion: fusion }, model);
        let t = 1000;
        for (const o of ops) {
          t += Number.isFinite(o.dt) ? o.dt : 0;
          apply(e, Number.isFinite(o.dt) ? t : o.dt, o);
          checkState(e.state);
        }
      }),
      { numRuns: RUNS },
    );
  });

  it('the engine: random attitudes with good readings always give a heading, and the right one', () => {
    const f = model.fieldAt(45, 10, 0, Date.UTC(2026, 5, 1));
    const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
    fc.assert(
      fc.property(
        fc.double({ min: 0, max: 360, noNaN: true }),
        fc.double({ min: -40, max: 40, noNaN: true }),
        fc.double({ min: -40, max: 40, noNaN: true }),
        (yaw, pitch, roll) => {
          const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up' }, model);
          e.position(45, 10, 0, Date.UTC(2026, 5, 1));
          const { mag, acc } = readings(attitude(yaw, pitch, roll), field);
          for (let t = 0; t < 1000; t += 20) {
            e.accelerometer(t, acc[0], acc[1], acc[2]);
            e.magnetometer(t, mag[0], mag[1], mag[2]);
          }
          checkState(e.state);
          expect(e.state.magneticHeadingDeg).not.toBeNull();
          // The right one: the heading of the top of the screen from the attitude itself (a noise-free
          // still phone: the filter has nothing to smooth), and the declination on top of it.
          const truth = trueHeadingOf(attitude(yaw, pitch, roll), referenceDevice('screen-up', 0))!;
          expect(headingError(e.state.headingDeg, truth)).toBeLessThan(0.01);
        },
      ),
      { numRuns: RUNS },
    );
  });

  it('the heading filters: any input, output in [0, 360)', () => {
    fc.assert(
      fc.property(
        fc.constantFrom('adaptive', 'an4248'),
        fc.array(fc.tuple(fc.double({ min: -1000, max: 10_000, noNaN: true }), anyNumber), { maxLength: 200 }),
        (kind, seq) => {
          const f = createHeadingFilter({ kind: kind as 'adaptive' | 'an4248' });
          let t = 0;
          for (const [dt, h] of seq) {
            t += dt;
            const out = updateHeadingFilter(f, t, h);
            expect(out).toBeGreaterThanOrEqual(0);
            expect(out).toBeLessThan(360);
          }
        },
      ),
      { numRuns: RUNS },
    );
  });

  it('the solvers and the calibrator: any samples give a finite fit, null or a refusal, never a throw', () => {
    fc.assert(
      fc.property(fc.array(fc.tuple(anyNumber, anyNumber, anyNumber), { maxLength: 400 }), (pts) => {
        const samples = new Float64Array(pts.flat());
        for (const fitFn of [fit4, fit7, fit10]) {
          const r = fitFn(samples, pts.length);
          // A finite fit or none: nothing in between (random samples mostly support none).
          expect(r === null || (r.offsetUt.every(Number.isFinite) && Number.isFinite(r.fieldStrengthUt))).toBe(true);
        }
        const c = new Calibrator();
        for (const [x, y, z] of pts) c.add(0, x, y, z, z, x, y);
        const r = c.solve(null);
        // A finite calibration, or a refusal of a known kind that says why.
        if ('reason' in r) {
          expect(['too-few-samples', 'not-diverse', 'out-of-bounds']).toContain(r.reason);
          expect(r.message).toMatch(/\w/);
        } else {
          expect(r.offsetUt.every(Number.isFinite)).toBe(true);
        }
      }),
      { numRuns: RUNS },
    );
  });

  it('the trace reader: any JSON value, and any bytes, is a Trace or a TraceError naming the file', () => {
    fc.assert(
      fc.property(fc.jsonValue({ maxDepth: 6 }), (v) => {
        try {
          readTrace(v, 'random.trace.json');
        } catch (e) {
          expect(e).toBeInstanceOf(TraceError);
          expect((e as Error).message).toContain('random.trace.json');
        }
      }),
      { numRuns: RUNS },
    );
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 2000 }), (bytes) => {
        let json: unknown;
        try {
          json = JSON.parse(Buffer.from(bytes).toString('utf8'));
        } catch {
          return;
        } // not JSON: the command says so before the reader
        try {
          readTrace(json, 'bytes.trace.json');
        } catch (e) {
          expect(e).toBeInstanceOf(TraceError);
        }
      }),
      { numRuns: RUNS },
    );
  });

  it('a trace with nearly right rows (wrong types, short rows, NaN-like values) is refused with the row named', () => {
    const base = () => ({
      format: 'compass-trace',
      version: 1,
      meta: { recordedAt: '2026-01-01T00:00:00Z' },
      magnetometer: [
        [0, 1, 2, 3],
        [10, 1, 2, 3],
      ],
      accelerometer: [[0, 0, 0, 9.8]],
    });
    fc.assert(
      fc.property(
        fc.integer({ min: 0, max: 1 }),
        fc.integer({ min: 0, max: 3 }),
        fc.oneof(fc.string(), fc.constant(null), fc.boolean(), fc.object(), fc.constant([])),
        (row, col, bad) => {
          const j = base();
          (j.magnetometer[row] as unknown[])[col] = bad;
          expect(() => readTrace(j, 'near.trace.json')).toThrow(new RegExp(`near\\.trace\\.json: magnetometer row ${row}`));
        },
      ),
      { numRuns: RUNS },
    );
  });

  it('the calibration reader: any JSON value is a calibration or a CalibrationFileError', () => {
    fc.assert(
      fc.property(fc.jsonValue({ maxDepth: 5 }), (v) => {
        try {
          const c = calibrationFromJson(v, 'cal.json');
          expect(c.offsetUt.every(Number.isFinite)).toBe(true);
        } catch (e) {
          expect(e).toBeInstanceOf(CalibrationFileError);
        }
      }),
      { numRuns: RUNS },
    );
  });

  it('the worker: any batch of numbers, any count, never throws and answers with a state', () => {
    fc.assert(
      fc.property(fc.array(anyNumber, { maxLength: 60 * READING_STRIDE }), fc.integer({ min: -5, max: 100 }), (nums, count) => {
        const ws = createWorkerState(model);
        const reply = handle(ws, { type: 'readings', readings: new Float64Array(nums), count });
        expect(reply?.type).toBe('state');
      }),
      { numRuns: RUNS },
    );
  });
});
