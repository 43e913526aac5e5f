/**
 * AbsoluteOrientationSensor: the phone's own fusion of magnetometer, accelerometer and
 * gyroscope (Chrome on Android, no flag). Its quaternion rotates the device frame into ENU
 * referenced to magnetic north; the engine takes the heading of the reference direction from it,
 * judged against the Gyroscope beside it (also there by default), which no magnet bends.
 */
import { ReadingKind } from '../protocol/messages';
import { type GenericSensor, sensorClass, startGenericSensor, startOptionalGyroscope } from './generic-sensor';
import { type RunningSource, type SourceHooks, SourceFailure } from './source';

interface OrientationSensor extends GenericSensor {
  readonly quaternion?: ArrayLike<number> | null;
}

export const absoluteOrientationAvailable = () => sensorClass('AbsoluteOrientationSensor') !== null;

export async function startAbsoluteOrientationSource({ sink, onFault }: SourceHooks): Promise<RunningSource> {
  if (!absoluteOrientationAvailable()) throw new SourceFailure('unavailable', 'This browser has no AbsoluteOrientationSensor.');
  const sensor = await startGenericSensor<OrientationSensor>(
    'AbsoluteOrientationSensor',
    'orientation sensor',
    60,
    (s) => {
      const q = s.quaternion;
      if (!q || q.length !== 4 || s.timestamp == null) return false;
      sink(ReadingKind.AbsoluteOrientation, s.timestamp, q[0], q[1], q[2], q[3]);
      return true;
    },
    onFault,
  );
  const stopGyro = startOptionalGyroscope(sink);
  return {
    id: 'absolute-orientation',
    stop: () => {
      sensor.stop();
      stopGyro();
    },
  };
}
