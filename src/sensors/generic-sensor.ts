/**
 * One W3C Generic Sensor, started the careful way: the constructor may throw (policy), the
 * `error` event may say denied or unreadable (Chromium reports NotReadableError for a sensor
 * started before it was ready, so that one is retried once), and a sensor that never reads
 * is a failure too.
 */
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
  name: string, label: string, frequencyHz: number,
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
        setTimeout(() => { try { sensor.start(); } catch { /* the error event reports it */ } }, RETRY_DELAY_MS);
        return;
      }
      const failure = sensorFailure(label, err);
      if (started) { onFault(failure); return; }
      clearTimeout(timer);
      sensor.stop();
      reject(failure);
    });
    sensor.start();
  });
}
