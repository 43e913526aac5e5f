/**
 * Main thread: sensors → batched readings → worker → state → rose. Keep this bundle small:
 * the maths lives in the worker.
 */
import { PROTOCOL_VERSION, READING_STRIDE, type FromWorker, type ToWorker, type ReadingKind } from './protocol/messages';
import { genericSensorsAvailable, startGenericSensors } from './sensors/generic-sensors';
import { RoseView, buildTicks } from './ui/rose';

const $ = <T extends Element>(sel: string) => document.querySelector(sel) as T;
const statusEl = $<HTMLElement>('#status');
const say = (msg: string) => { statusEl.textContent = msg; };

const rose = new RoseView(
  $<SVGGElement>('#dial'), $<HTMLElement>('#heading'), $<HTMLElement>('#heading-digits'),
  $<HTMLElement>('#heading-cardinal'), $<HTMLElement>('#details'),
  matchMedia('(prefers-reduced-motion: reduce)').matches,
);
buildTicks($<SVGGElement>('#ticks'));

let worker: Worker;
function startWorker(): void {
  worker = new Worker(new URL('./worker/compass.worker.ts', import.meta.url), { type: 'module' });
  worker.onmessage = (ev: MessageEvent<FromWorker>) => {
    const m = ev.data;
    if (m.type === 'state') rose.update(m.state);
    else if (m.type === 'error') say(m.message);
  };
  worker.onerror = () => { worker.terminate(); startWorker(); resendContext(); };
  post({ type: 'hello', version: PROTOCOL_VERSION });
}
const post = (m: ToWorker, transfer: Transferable[] = []) => worker.postMessage(m, transfer);

// Readings are batched once per animation frame and sent in a transferable buffer.
let batch = new Float64Array(64 * READING_STRIDE);
let count = 0;
function push(kind: ReadingKind, tMs: number, x: number, y: number, z: number): void {
  if ((count + 1) * READING_STRIDE > batch.length) {
    const bigger = new Float64Array(Math.max(64 * READING_STRIDE, batch.length * 2));
    bigger.set(batch);
    batch = bigger;
  }
  batch.set([kind, tMs, x, y, z], count * READING_STRIDE);
  count++;
}

let lastPosition: ToWorker | null = null;
function resendContext(): void {
  if (lastPosition) post(lastPosition);
}

function screenAngle(): number {
  return screen.orientation?.angle ?? 0;
}

let lastFrame = performance.now();
function frame(now: number): void {
  if (count > 0) {
    const buf = batch;
    const capacity = buf.length; // read before the transfer detaches it
    post({ type: 'readings', readings: buf, count }, [buf.buffer]);
    batch = new Float64Array(capacity);
    count = 0;
  }
  rose.frame(now - lastFrame);
  lastFrame = now;
  requestAnimationFrame(frame);
}

function watchPosition(): void {
  if (!('geolocation' in navigator)) { say('No location on this device: showing magnetic north.'); return; }
  navigator.geolocation.watchPosition(
    (p) => {
      lastPosition = { type: 'position', latDeg: p.coords.latitude, lonDeg: p.coords.longitude, altKm: (p.coords.altitude ?? 0) / 1000, epochMs: Date.now() };
      post(lastPosition);
    },
    (err) => {
      // Code 2 (position unavailable) is often transient; keep the watch.
      if (err.code === 1) say('Location refused: showing magnetic north. Allow location to get true north.');
    },
    { enableHighAccuracy: false, maximumAge: 60_000, timeout: 30_000 },
  );
}

function start(): void {
  if (!isSecureContext) { say('Sensors need a secure connection: open this page over HTTPS.'); return; }
  if (!genericSensorsAvailable()) {
    say('No compass sensor on this device (in Chrome, the magnetometer needs chrome://flags/#enable-generic-sensor-extra-classes).');
    return;
  }
  startWorker();
  const sendScreen = () => push(4 as ReadingKind, performance.now(), screenAngle(), 0, 0);
  sendScreen();
  screen.orientation?.addEventListener('change', sendScreen);
  startGenericSensors(push, say);
  say('Hold the phone flat, or upright to aim the camera.');
  watchPosition();
  requestAnimationFrame(frame);
}

start();
