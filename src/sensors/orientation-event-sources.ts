/**
 * The DeviceOrientation events: `deviceorientationabsolute` (Chrome; alpha from magnetic
 * north) and iOS Safari's `deviceorientation` with `webkitCompassHeading`, which needs
 * `DeviceOrientationEvent.requestPermission()` from a tap first. Beside either, `devicemotion`'s
 * `rotationRate` is the gyroscope (iOS asks for it with `DeviceMotionEvent.requestPermission()`,
 * from the same tap).
 */
import { ReadingKind } from '../protocol/messages';
import { FIRST_READING_TIMEOUT_MS, type RunningSource, type SourceHooks, SourceFailure, type SourceId } from './source';

interface WebkitOrientationEvent extends DeviceOrientationEvent {
  readonly webkitCompassHeading?: number | null;
  readonly webkitCompassAccuracy?: number | null;
}
interface PermissionApi {
  requestPermission?: (absolute?: boolean) => Promise<'granted' | 'denied'>;
}

const RAD_PER_DEG = Math.PI / 180;

/**
 * `devicemotion`'s rotationRate as the gyroscope, rad/s in the device frame. Every browser gives
 * alpha, beta and gamma about the device's x, y and z axes (the spec was changed to say so,
 * w3c/deviceorientation#43), in degrees per second. Returns a function that stops listening.
 */
function listenMotion(hooks: SourceHooks): () => void {
  const handler = (ev: Event) => {
    const r = (ev as DeviceMotionEvent).rotationRate;
    if (!r || r.alpha == null || r.beta == null || r.gamma == null) return;
    hooks.sink(ReadingKind.Gyroscope, ev.timeStamp, r.alpha * RAD_PER_DEG, r.beta * RAD_PER_DEG, r.gamma * RAD_PER_DEG, 0);
  };
  window.addEventListener('devicemotion', handler);
  return () => window.removeEventListener('devicemotion', handler);
}

export const absoluteEventAvailable = () => typeof window !== 'undefined' && 'ondeviceorientationabsolute' in window;

/**
 * iOS 13+: orientation events need a permission asked from a tap. (Chromium has
 * `requestPermission` too, for compatibility, so it alone does not mean iOS.)
 */
export const webkitNeedsPermission = () =>
  typeof DeviceOrientationEvent !== 'undefined' && typeof (DeviceOrientationEvent as unknown as PermissionApi).requestPermission === 'function';

/** Only WebKit on iOS declares `webkitCompassHeading` on the event's prototype. */
export const webkitAvailable = () => typeof DeviceOrientationEvent !== 'undefined' && 'webkitCompassHeading' in DeviceOrientationEvent.prototype;

/**
 * Listens to `type`; resolves at the first event `read` accepts. An event without values
 * (Chromium fires one with nulls when there is no sensor) is a failure, not a heading.
 */
function listen(
  id: SourceId,
  type: string,
  label: string,
  read: (ev: WebkitOrientationEvent) => boolean | 'empty',
  { onFault }: SourceHooks,
): Promise<RunningSource> {
  return new Promise((resolve, reject) => {
    let started = false;
    const stop = () => window.removeEventListener(type, handler);
    const timer = setTimeout(() => {
      if (started) return;
      stop();
      reject(new SourceFailure('no-readings', `The ${label} gave no readings.`));
    }, FIRST_READING_TIMEOUT_MS);
    function handler(ev: Event): void {
      const r = read(ev as WebkitOrientationEvent);
      if (r === 'empty') {
        if (started) onFault(new SourceFailure('unavailable', `The ${label} stopped giving values.`));
        else {
          clearTimeout(timer);
          stop();
          reject(new SourceFailure('unavailable', `This device has no ${label}.`));
        }
        return;
      }
      if (!r || started) return;
      started = true;
      clearTimeout(timer);
      resolve({ id, stop });
    }
    window.addEventListener(type, handler);
  });
}

/** Adds the gyroscope (devicemotion) to a started source, and stops it with the source. */
async function withMotion(started: Promise<RunningSource>, hooks: SourceHooks): Promise<RunningSource> {
  const source = await started;
  const stopMotion = listenMotion(hooks);
  return {
    id: source.id,
    stop: () => {
      source.stop();
      stopMotion();
    },
  };
}

export function startAbsoluteEventSource(hooks: SourceHooks): Promise<RunningSource> {
  if (!absoluteEventAvailable()) return Promise.reject(new SourceFailure('unavailable', 'This browser has no deviceorientationabsolute event.'));
  return withMotion(
    listen(
      'deviceorientationabsolute',
      'deviceorientationabsolute',
      'device orientation sensor',
      (ev) => {
        if (ev.alpha == null || ev.beta == null || ev.gamma == null) return 'empty';
        hooks.sink(ReadingKind.DeviceOrientationAbsolute, ev.timeStamp, ev.alpha, ev.beta, ev.gamma, 0);
        return true;
      },
      hooks,
    ),
    hooks,
  );
}

/** Must be called from a tap (user activation) when `webkitNeedsPermission()`. */
export async function startWebkitSource(hooks: SourceHooks): Promise<RunningSource> {
  if (!webkitAvailable()) throw new SourceFailure('unavailable', 'This browser has no iOS compass heading.');
  if (webkitNeedsPermission()) {
    let answer: string;
    try {
      answer = await (DeviceOrientationEvent as unknown as Required<PermissionApi>).requestPermission();
    } catch {
      throw new SourceFailure('denied', 'The compass needs a tap to start: tap "Start compass".');
    }
    if (answer !== 'granted') {
      throw new SourceFailure(
        'denied',
        "Motion & orientation access was refused. Allow it in Settings › Safari › Motion & Orientation Access (or the app's website settings), then reload.",
      );
    }
    // The gyroscope (devicemotion) is asked for in the same tap; without it the compass still works.
    const motion = typeof DeviceMotionEvent !== 'undefined' ? (DeviceMotionEvent as unknown as PermissionApi).requestPermission : undefined;
    if (typeof motion === 'function') await motion.call(DeviceMotionEvent).catch(() => 'denied');
  }
  // Events without webkitCompassHeading (another browser's relative ones) are not a compass:
  // they are ignored, and the timeout decides.
  return withMotion(
    listen(
      'webkit',
      'deviceorientation',
      'iOS compass',
      (ev) => {
        const h = ev.webkitCompassHeading;
        if (h == null || !Number.isFinite(h)) return false;
        const acc = ev.webkitCompassAccuracy;
        // beta and gamma are iOS's tilt, which the heading is measured in; NaN when missing.
        hooks.sink(ReadingKind.WebkitCompass, ev.timeStamp, h, acc == null || !Number.isFinite(acc) ? -1 : acc, ev.beta ?? NaN, ev.gamma ?? NaN);
        return true;
      },
      hooks,
    ),
    hooks,
  );
}
