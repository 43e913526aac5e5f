/**
 * Replays a trace through an engine exactly as the app feeds it: every stream merged in `t`
 * order, one reading at a time. At equal times the slower context goes first (screen, position,
 * gyroscope, accelerometer), so a magnetometer reading sees the accelerometer reading taken with it.
 *
 * `source: 'orientation'` replays the default browser paths instead: the platform's own fused
 * attitude (the trace's `orientation` stream, as AbsoluteOrientationSensor gives it) or, in a
 * trace without one, iOS's compass heading (its `compassHeading` stream), with the gyroscope
 * beside it, and neither the magnetometer nor the accelerometer.
 *
 * `rates: 'browser'` first resamples the trace to the rates Chrome delivers (browser-rates.ts).
 */
import { type SensorRates, traceAtRates } from './browser-rates';
import type { CompassEngine, EngineState } from './engine';
import type { Trace, TraceStream } from './trace';

export interface ReplayOptions {
  /** Leave the gyroscope stream out, as on a phone without one. */
  noGyro?: boolean;
  /** What the heading is made from: the raw field (the default) or the platform's orientation. */
  source?: 'raw' | 'orientation';
  /** The streams as recorded (the default), or resampled to what Chrome delivers (browser-rates.ts). */
  rates?: SensorRates;
}

/**
 * Calls `onHeading` after every heading reading (a magnetometer reading, or with
 * `source: 'orientation'` an orientation row) with the engine's state, whether the engine used
 * the reading, and the row's own time (a refused row's state still holds the last used time).
 */
export function replayTrace(
  recorded: Trace,
  engine: CompassEngine,
  onHeading: (state: EngineState, used: boolean, rowTMs: number) => void,
  options: ReplayOptions = {},
): void {
  const platform = options.source === 'orientation';
  const trace = traceAtRates(recorded, options.rates);
  // Order of precedence at equal t: lower index first.
  const streams: Array<TraceStream | null> = [
    trace.screen,
    trace.geolocation,
    options.noGyro ? null : trace.gyroscope,
    platform ? null : trace.accelerometer,
    platform ? null : trace.magnetometer,
    platform ? trace.orientation : null,
    platform && !trace.orientation ? trace.compassHeading : null,
  ];
  const idx = [0, 0, 0, 0, 0, 0, 0];
  const altKm = trace.location?.altKm ?? 0;
  if (trace.location) engine.position(trace.location.lat, trace.location.lon, altKm, trace.recordedAtMs);
  for (;;) {
    let best = -1;
    let bestT = Infinity;
    for (let k = 0; k < streams.length; k++) {
      const s = streams[k];
      if (!s || idx[k] >= s.rows) continue;
      const t = s.values[idx[k] * s.width];
      if (t < bestT) {
        bestT = t;
        best = k;
      }
    }
    if (best < 0) return;
    const s = streams[best]!;
    const o = idx[best]++ * s.width;
    const v = s.values;
    switch (best) {
      case 0:
        engine.screen(v[o], v[o + 1]);
        break;
      case 1:
        engine.position(v[o + 1], v[o + 2], altKm, trace.recordedAtMs);
        engine.course(v[o], v[o + 4], v[o + 5]);
        break;
      case 2:
        engine.gyroscope(v[o], v[o + 1], v[o + 2], v[o + 3]);
        break;
      case 3:
        engine.accelerometer(v[o], v[o + 1], v[o + 2], v[o + 3]);
        break;
      case 4:
        onHeading(engine.state, engine.magnetometer(v[o], v[o + 1], v[o + 2], v[o + 3]), v[o]);
        break;
      case 5:
        onHeading(engine.state, engine.orientationQuaternion(v[o], v[o + 1], v[o + 2], v[o + 3], v[o + 4], 'absolute-orientation'), v[o]);
        break;
      case 6:
        onHeading(engine.state, engine.compassHeading(v[o], v[o + 1], v[o + 2], v[o + 3], v[o + 4]), v[o]);
        break;
    }
  }
}
