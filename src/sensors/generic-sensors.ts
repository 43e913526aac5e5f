/**
 * W3C Generic Sensor source: Magnetometer + Accelerometer (+ Gyroscope when present), raw
 * readings in the device frame. Chrome ships Magnetometer only behind
 * chrome://flags/#enable-generic-sensor-extra-classes.
 */
import { ReadingKind } from '../protocol/messages';

export type ReadingSink = (kind: ReadingKind, tMs: number, x: number, y: number, z: number) => void;

interface XyzSensor extends EventTarget { x?: number; y?: number; z?: number; timestamp?: number; start(): void; stop(): void }
type SensorCtor = new (options: { frequency: number; referenceFrame?: 'device' | 'screen' }) => XyzSensor;

export function genericSensorsAvailable(): boolean {
  const w = globalThis as unknown as Record<string, unknown>;
  return typeof w.Magnetometer === 'function' && typeof w.Accelerometer === 'function';
}

/** Explains a sensor error (a DOMException) in words a user can act on. */
export function describeSensorError(name: string, err: unknown): string {
  const e = err as { name?: string; message?: string } | undefined;
  switch (e?.name) {
    case 'NotAllowedError': return `Permission to use the ${name} was refused. Allow motion sensors for this site in the browser's settings, then reload.`;
    case 'NotReadableError': return `The ${name} could not be started. Another app may be using it; close it and reload.`;
    case 'SecurityError': return `This page is not allowed to use the ${name} (Permissions-Policy or an insecure connection). Open it over HTTPS.`;
    default: return `The ${name} failed: ${e?.message ?? String(err)}.`;
  }
}

/** Starts the sensors; calls `onError` with a message; retries a failed start once. Returns a stop function. */
export function startGenericSensors(sink: ReadingSink, onError: (message: string) => void): () => void {
  const w = globalThis as unknown as Record<string, SensorCtor | undefined>;
  const started: XyzSensor[] = [];
  const start = (ctorName: string, label: string, kind: ReadingKind, frequency: number, optional: boolean) => {
    const Ctor = w[ctorName];
    if (typeof Ctor !== 'function') return;
    let sensor: XyzSensor;
    try {
      sensor = new Ctor({ frequency, referenceFrame: 'device' });
    } catch (err) {
      if (!optional) onError(describeSensorError(label, err));
      return;
    }
    let retried = false;
    sensor.addEventListener('reading', () => {
      const { x, y, z, timestamp } = sensor;
      if (x === undefined || y === undefined || z === undefined || timestamp === undefined) return;
      sink(kind, timestamp, x, y, z);
    });
    sensor.addEventListener('error', (ev) => {
      const err = (ev as unknown as { error?: { name?: string } }).error;
      if (!retried && err?.name === 'NotReadableError') {
        retried = true;
        setTimeout(() => { try { sensor.start(); } catch { /* reported below */ } }, 500);
        return;
      }
      if (!optional) onError(describeSensorError(label, err));
    });
    sensor.start();
    started.push(sensor);
  };
  start('Accelerometer', 'accelerometer', ReadingKind.Accelerometer, 60, false);
  start('Magnetometer', 'magnetometer', ReadingKind.Magnetometer, 10, false);
  start('Gyroscope', 'gyroscope', ReadingKind.Gyroscope, 60, true);
  return () => started.forEach((s) => s.stop());
}
