/**
 * One W3C Generic Sensor, started the careful way: the constructor may throw (policy), the
 * `error` event may say denied or unreadable (Chromium reports NotReadableError for a sensor
 * started before it was ready, so that one is retried once), and a sensor that never reads
 * is a failure too.
 */
import { ReadingKind } from '../protocol/messages';
import { FIRST_READING_TIMEOUT_MS, SourceFailure, sensorFailure } from './source';

export interface GenericSensor extends EventTarget {
  readonly timestamp?: number;
  start(): void;
  stop(): void;
}
type SensorCtor<S> = new (options: { frequency: number; referenceFrame: 'device' }) => S;

/** The constructor of a sensor class, or null when this browser does not have it. */
export function sensorClass<S extends GenericSensor>(name: string): SensorCtor<S> | null {
  const c = (globalThis as Record<string, unknown>)[name];
  return typeof c === 'function' ? (c as SensorCtor<S>) : null;
}

const RETRY_DELAY_MS = 500;

/**
 * Starts `name` and resolves with the sensor at its first reading. `onReading` gets every
 * reading (the first included); `onFault` gets an error after the start succeeded.
 */
export function startGenericSensor<S extends GenericSensor>(
  name: string,
  label: string,
  frequencyHz: number,
  onReading: (sensor: S) => boolean,
  onFault: (f: SourceFailure) => void,
): Promise<S> {
  const Ctor = sensorClass<S>(name);
  if (!Ctor) return Promise.reject(new SourceFailure('unavailable', `This browser has no ${label}.`));
  let sensor: S;
  try {
    sensor = new Ctor({ frequency: frequencyHz, referenceFrame: 'device' });
  } catch (err) {
    return Promise.reject(sensorFailure(label, err));
  }
  return new Promise<S>((resolve, reject) => {
    let started = false;
    let retried = false;
    const timer = setTimeout(() => {
      if (started) return;
      sensor.stop();
      reject(new SourceFailure('no-readings', `The ${label} gave no readings.`));
    }, FIRST_READING_TIMEOUT_MS);
    sensor.addEventListener('reading', () => {
      if (!onReading(sensor) || started) return;
      started = true;
      clearTimeout(timer);
      resolve(sensor);
    });
    sensor.addEventListener('error', (ev) => {
      const err = (ev as Event & { error?: { name?: string } }).error;
      if (!started && !retried && err?.name === 'NotReadableError') {
        retried = true;
        setTimeout(() => {
          try {
            sensor.start();
          } catch {
            /* the error event reports it */
          }
        }, RETRY_DELAY_MS);
        return;
      }
      const failure = sensorFailure(label, err);
      if (started) {
        onFault(failure);
        return;
      }
      clearTimeout(timer);
      sensor.stop();
      reject(failure);
    });
    sensor.start();
  });
}

interface XyzSensor extends GenericSensor {
  readonly x?: number | null;
  readonly y?: number | null;
  readonly z?: number | null;
}

/**
 * A Generic Sensor `Gyroscope` beside another source, when the browser has one (Chrome does by
 * default): its rates go to the sink as they come; if it is missing, refused or never reads, the
 * source goes on without it. Returns a function that stops it.
 */
export function startOptionalGyroscope(sink: (kind: ReadingKind, tMs: number, a: number, b: number, c: number, d: number) => void): () => void {
  let gyro: XyzSensor | null = null;
  let stopped = false;
  if (sensorClass('Gyroscope')) {
    startGenericSensor<XyzSensor>(
      'Gyroscope',
      'gyroscope',
      60,
      (g) => {
        const { x, y, z, timestamp } = g;
        if (x == null || y == null || z == null || timestamp == null) return false;
        sink(ReadingKind.Gyroscope, timestamp, x, y, z, 0);
        return true;
      },
      () => {
        /* optional: the engine does without */
      },
    ).then(
      (g) => {
        if (stopped) g.stop();
        else gyro = g;
      },
      () => {
        /* no gyroscope */
      },
    );
  }
  return () => {
    stopped = true;
    gyro?.stop();
  };
}
