import { describe, expect, it } from 'vitest';
import { readTrace, TraceError, traceToJson, truthAt } from '../../src/core/trace';

const good = () => ({
  format: 'compass-trace',
  version: 1,
  meta: { recordedAt: '2026-05-01T12:00:00Z' },
  location: { lat: 60.2, lon: 24.6, altKm: 0.02 },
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
  geolocation: [[0, 60.2, 24.6, 10, null, null]],
  truth: {
    axis: 'screen-up',
    heading: [
      [0, 12.5],
      [50, null],
    ],
  },
  somethingNew: { ignored: true },
});

describe('trace reader', () => {
  it('reads a good trace and ignores keys it does not know', () => {
    const t = readTrace(good(), 'a.trace.json');
    expect(t.magnetometer.rows).toBe(2);
    expect(Array.from(t.magnetometer.values)).toEqual([0, 10, 20, -30, 100, 10, 20, -30]);
    expect(t.location).toEqual({ lat: 60.2, lon: 24.6, altKm: 0.02 });
    expect(Number.isNaN(t.geolocation!.values[4])).toBe(true);
    expect(truthAt(t.truth!, 10)).toBe(12.5);
    expect(truthAt(t.truth!, 60)).toBeNull();
    expect(truthAt(t.truth!, -1)).toBeNull();
  });

  it('round-trips through traceToJson', () => {
    const t = readTrace(good(), 'a');
    const again = readTrace(JSON.parse(JSON.stringify(traceToJson(t))), 'b');
    expect(Array.from(again.accelerometer.values)).toEqual(Array.from(t.accelerometer.values));
    expect(again.geolocation!.rows).toBe(1);
    expect(again.truth).toEqual(t.truth);
    expect(Array.from(again.orientation!.values)).toEqual(Array.from(t.orientation!.values));
  });

  it('reads the optional orientation stream ([t, x, y, z, w]); a trace without one has none', () => {
    const t = readTrace(good(), 'a');
    expect(t.orientation!.rows).toBe(2);
    expect(t.orientation!.width).toBe(5);
    const j = good() as Record<string, unknown>;
    delete j.orientation;
    expect(readTrace(j, 'b').orientation).toBeNull();
  });

  it("reads iOS's optional compassHeading stream ([t, heading, accuracy, beta, gamma], the tilt nullable); refuses a heading outside [0, 360]", () => {
    const j = good() as Record<string, unknown>;
    j.compassHeading = [
      [0, 359.5, 12, 1.5, -2],
      [50, 0.5, -1, null, null],
    ];
    const t = readTrace(j, 'a');
    expect(t.compassHeading!.rows).toBe(2);
    expect([...t.compassHeading!.values]).toEqual([0, 359.5, 12, 1.5, -2, 50, 0.5, -1, NaN, NaN]);
    expect(readTrace(good(), 'b').compassHeading).toBeNull();
    j.compassHeading = [[0, 361, 12, 0, 0]];
    expect(() => readTrace(j, 'x.trace.json')).toThrow(/x\.trace\.json: compassHeading row 0: the compass heading must be in \[0, 360\] degrees, got 361/);
    j.compassHeading = [[0, 10, null, 0, 0]];
    expect(() => readTrace(j, 'x.trace.json')).toThrow(/compassHeading row 0: value 2/);
  });

  const cases: Array<[string, (j: any) => void, RegExp]> = [
    ['missing format', (j) => delete j.format, /x\.trace\.json: format/],
    ['unknown version', (j) => (j.version = 2), /unknown version 2/],
    ['missing recordedAt', (j) => delete j.meta.recordedAt, /meta\.recordedAt is required/],
    ['missing magnetometer', (j) => delete j.magnetometer, /magnetometer is required/],
    ['missing accelerometer', (j) => delete j.accelerometer, /accelerometer is required/],
    ['short row', (j) => (j.magnetometer[1] = [100, 1, 2]), /magnetometer row 1: expected 4 values, got 3/],
    ['non-finite', (j) => (j.accelerometer[0][2] = 'x'), /accelerometer row 0: value 2 must be a finite number/],
    ['null in a vector', (j) => (j.magnetometer[0][1] = null), /magnetometer row 0: value 1/],
    ['t backwards', (j) => (j.magnetometer[1][0] = -5), /magnetometer row 1: t goes backwards/],
    [
      'a quaternion that is not a rotation',
      (j) => (j.orientation[1] = [16, 0, 0, 0.5, 0.5]),
      /orientation row 1: the quaternion must have unit length, got 0\.7071/,
    ],
    ['a short orientation row', (j) => (j.orientation[0] = [0, 0, 0, 1]), /orientation row 0: expected 5 values, got 4/],
    ['bad screen angle', (j) => (j.screen[1][1] = 45), /screen row 1: screen angle must be 0, 90, 180 or 270/],
    ['bad latitude', (j) => (j.geolocation[0][1] = 95), /geolocation row 0: latitude/],
    ['bad truth heading', (j) => (j.truth.heading[0][1] = 360), /truth\.heading row 0/],
    ['bad truth axis', (j) => (j.truth.axis = 'top'), /truth\.axis/],
    ['not an object', (j) => (j.meta = []), /meta is required/],
  ];
  it.each(cases)('rejects %s, naming the file, stream and row', (_name, mutate, message) => {
    const j = good();
    mutate(j);
    expect(() => readTrace(j, 'x.trace.json')).toThrow(TraceError);
    expect(() => readTrace(j, 'x.trace.json')).toThrow(message);
  });

  it('rejects something that is not a trace at all', () => {
    for (const v of [null, 42, 'text', [], [1, 2]]) expect(() => readTrace(v, 'f')).toThrow(/f: a trace must be a JSON object/);
  });
});
