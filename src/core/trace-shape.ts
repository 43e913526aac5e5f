/**
 * A trace's streams and how large they may be: one table that the reader (trace.ts), its two
 * scans (trace-json.ts, trace-scan.ts), the writer and the page's recorder share, so that a new
 * stream is added in one place. Its own module so that they share it without importing each other.
 */

/** Upper bound on rows in one stream: 10 h at 100 Hz. Bigger is an error, not a freeze. */
export const MAX_TRACE_ROWS = 3_600_000;

export type TraceStreamName = 'magnetometer' | 'accelerometer' | 'gyroscope' | 'orientation' | 'screen' | 'compassHeading' | 'geolocation';

/** Each stream's row: its width, t included, and the first value that may be null (docs/trace-format.md). */
export const TRACE_STREAMS: Readonly<Record<TraceStreamName, { width: number; nullableFrom?: number }>> = {
  magnetometer: { width: 4 },
  accelerometer: { width: 4 },
  gyroscope: { width: 4 },
  orientation: { width: 5 },
  screen: { width: 2 },
  // iOS's compass: its tilt (beta, gamma) is null when the event gave none.
  compassHeading: { width: 5, nullableFrom: 3 },
  // A fix's speed and course are null when the receiver gave none.
  geolocation: { width: 6, nullableFrom: 4 },
};
