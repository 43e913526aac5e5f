/**
 * The browser-rate resampling (src/core/browser-rates.ts) against hand-built streams whose
 * answer is known by counting: which readings a poll every period delivers, with their own stamps.
 */
import { describe, expect, it } from 'vitest';
import { CHROME_SENSOR_RATES, resampleStream, resampleToBrowserRates } from '../../src/core/browser-rates';
import type { Trace, TraceStream } from '../../src/core/trace';

/** A stream of [t, x, y, z] rows. */
function stream(rows: number[][]): TraceStream {
  const width = rows[0]?.length ?? 4;
  return { width, rows: rows.length, values: Float64Array.from(rows.flat()) };
}
const stamps = (s: TraceStream) => Array.from({ length: s.rows }, (_, i) => s.values[i * s.width]);
const row = (s: TraceStream, i: number) => Array.from(s.values.subarray(i * s.width, (i + 1) * s.width));

/** Readings every `stepMs` from `t0`, each with distinct values (x = its index). */
function ramp(t0: number, stepMs: number, n: number): TraceStream {
  return stream(Array.from({ length: n }, (_, i) => [t0 + i * stepMs, i, 2 * i, -i]));
}

describe('resampleStream: the latest reading at each poll, each once, with its own stamp', () => {
  it('100 Hz at 10 Hz: the readings at 0, 100, … 900 ms, and at the poll of 1000 ms the last one (990 ms)', () => {
    const out = resampleStream(ramp(0, 10, 100), 10);
    expect(stamps(out)).toEqual([0, 100, 200, 300, 400, 500, 600, 700, 800, 900, 990]);
    // The values are those of the reading delivered, untouched.
    expect(row(out, 3)).toEqual([300, 30, 60, -30]);
    expect(row(out, 10)).toEqual([990, 99, 198, -99]);
  });

  it('200 Hz with an offset clock at 60 Hz: polls every 16.67 ms from the first reading, the latest at or before each', () => {
    // Readings at 1000, 1005, 1010, …; polls at 1000, 1016.67, 1033.33, 1050, …
    const out = resampleStream(ramp(1000, 5, 61), 60);
    // Three polls in every 50 ms: the readings at +15, +30 and +50 ms.
    const expected = [1000, ...Array.from({ length: 6 }, (_, j) => [1015 + 50 * j, 1030 + 50 * j, 1050 + 50 * j]).flat()];
    expect(stamps(out)).toEqual(expected);
    expect(out.rows).toBe(19);
  });

  it('a stream slower than the rate (50 Hz at 60 Hz): every reading once, none repeated at the polls between', () => {
    const s = ramp(0, 20, 50);
    const out = resampleStream(s, 60);
    expect(stamps(out)).toEqual(stamps(s));
  });

  it('a reading whose values did not change is not sent again (the Generic Sensor API sends changes only)', () => {
    // 100 Hz; the values hold still from 200 to 600 ms, then change again.
    const rows = Array.from({ length: 100 }, (_, i) => {
      const t = i * 10;
      const v = t >= 200 && t <= 600 ? 20 : i;
      return [t, v, 0, 0];
    });
    const out = resampleStream(stream(rows), 10);
    // Polls at 0, 100, 200 (value 20 first seen), 300…600 (still 20: not sent), 700, 800, 900, 1000 (990).
    expect(stamps(out)).toEqual([0, 100, 200, 700, 800, 900, 990]);
  });

  it('a gap in the recording: nothing between, and the first reading after it at the next poll', () => {
    const rows = [...Array.from({ length: 11 }, (_, i) => [i * 10, i, 0, 0]), ...Array.from({ length: 11 }, (_, i) => [60_000 + i * 10, 100 + i, 0, 0])];
    const out = resampleStream(stream(rows), 10);
    // Polls at 0 and 100 before the gap; after it, the poll at 60 000 ms takes the reading stamped 60 000.
    expect(stamps(out)).toEqual([0, 100, 60_000, 60_100]);
  });

  it('a burst at one time delivers its last reading; a rate that is no rate leaves the stream as it is', () => {
    const out = resampleStream(
      stream([
        [0, 1, 0, 0],
        [0, 2, 0, 0],
        [0, 3, 0, 0],
        [50, 4, 0, 0],
      ]),
      10,
    );
    expect(out.rows).toBe(2);
    expect(row(out, 0)).toEqual([0, 3, 0, 0]);
    expect(row(out, 1)).toEqual([50, 4, 0, 0]);
    const s = ramp(0, 10, 5);
    for (const hz of [0, -10, NaN, Infinity]) expect(resampleStream(s, hz)).toBe(s);
    expect(resampleStream(stream([]), 10).rows).toBe(0);
  });
});

describe('resampleToBrowserRates: the trace as Chrome hands it to the page', () => {
  const trace: Trace = {
    meta: { recordedAt: '2026-01-01T00:00:00Z' },
    recordedAtMs: Date.parse('2026-01-01T00:00:00Z'),
    location: { lat: 60, lon: 25, altKm: 0 },
    magnetometer: ramp(0, 10, 300), // 100 Hz for 3 s
    accelerometer: ramp(2, 5, 600), // 200 Hz
    gyroscope: ramp(3, 5, 600),
    orientation: stream(Array.from({ length: 300 }, (_, i) => [i * 10, 0, 0, Math.sin(i / 1000), Math.cos(i / 1000)])),
    screen: stream([
      [0, 0],
      [1500, 90],
    ]),
    compassHeading: null,
    geolocation: stream([[0, 60, 25, 5, NaN, NaN]]),
    truth: {
      axis: 'screen-up',
      heading: [
        [0, 10],
        [2000, 20],
      ],
    },
  };

  it('magnetometer at 10 Hz, the motion streams at 60 Hz; the screen, geolocation and truth as they are; the input untouched', () => {
    const before = Float64Array.from(trace.magnetometer.values);
    const out = resampleToBrowserRates(trace);
    expect(CHROME_SENSOR_RATES).toEqual({ magnetometerHz: 10, accelerometerHz: 60, gyroscopeHz: 60, orientationHz: 60 });
    // 3 s: 30 polls after the first, plus the first.
    expect(out.magnetometer.rows).toBe(31);
    expect(out.accelerometer.rows).toBe(181);
    expect(out.gyroscope!.rows).toBe(181);
    expect(out.orientation!.rows).toBe(181); // 100 Hz at 60 Hz polls: a new reading at every poll
    expect(out.screen).toBe(trace.screen);
    expect(out.geolocation).toBe(trace.geolocation);
    expect(out.truth).toBe(trace.truth);
    expect(out.location).toBe(trace.location);
    expect(trace.magnetometer.values).toEqual(before);
    expect(trace.magnetometer.rows).toBe(300);
  });

  it('no gyroscope or orientation stays none', () => {
    const out = resampleToBrowserRates({ ...trace, gyroscope: null, orientation: null });
    expect(out.gyroscope).toBeNull();
    expect(out.orientation).toBeNull();
  });
});
