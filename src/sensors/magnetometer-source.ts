/**
 * The full path: raw Magnetometer + Accelerometer (+ Gyroscope when present) in the device
 * frame, so the engine sees the field itself (strength, dip, calibration, interference).
 * Chrome has Magnetometer only behind chrome://flags/#enable-generic-sensor-extra-classes.
 */
import { ReadingKind } from '../protocol/messages';
import { type GenericSensor, sensorClass, startGenericSensor, startOptionalGyroscope } from './generic-sensor';
import { type RunningSource, type SourceHooks, SourceFailure } from './source';

interface XyzSensor extends GenericSensor {
  readonly x?: number | null;
  readonly y?: number | null;
  readonly z?: number | null;
}

export const magnetometerAvailable = () => sensorClass('Magnetometer') !== null && sensorClass('Accelerometer') !== null;

export async function startMagnetometerSource({ sink, onFault }: SourceHooks): Promise<RunningSource> {
  if (!magnetometerAvailable()) throw new SourceFailure('unavailable', 'This browser has no Magnetometer.');
  const forward = (kind: ReadingKind) => (s: XyzSensor) => {
    const { x, y, z, timestamp } = s;
    if (x == null || y == null || z == null || timestamp == null) return false;
    sink(kind, timestamp, x, y, z, 0);
    return true;
  };
  const sensors: XyzSensor[] = [];
  const stop = () => {
    for (const s of sensors) s.stop();
  };
  try {
    // Both must read before this source counts as working; the gyroscope is a bonus.
    const [acc, mag] = await Promise.allSettled([
      startGenericSensor<XyzSensor>('Accelerometer', 'accelerometer', 60, forward(ReadingKind.Accelerometer), onFault),
      startGenericSensor<XyzSensor>('Magnetometer', 'magnetometer', 10, forward(ReadingKind.Magnetometer), onFault),
    ]);
    if (acc.status === 'fulfilled') sensors.push(acc.value);
    if (mag.status === 'fulfilled') sensors.push(mag.value);
    if (acc.status === 'rejected') throw acc.reason;
    if (mag.status === 'rejected') throw mag.reason;
  } catch (err) {
    stop();
    throw err;
  }
  const stopGyro = startOptionalGyroscope(sink);
  return {
    id: 'magnetometer',
    stop: () => {
      stop();
      stopGyro();
    },
  };
}
