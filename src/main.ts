/**
 * The page: sensors → batched readings → worker → state → rose. It owns the browser APIs the
 * worker cannot have (sensors, geolocation, storage, wake lock, service worker) and no maths.
 * This file is the wiring: the shared objects (status board, reading batcher, sensor supervisor)
 * are made here and handed to the controllers (page/controllers/) that use them.
 * Keep this bundle small: the engine lives in the worker.
 */
import { registerSW } from 'virtual:pwa-register';
import { type FromWorker, ReadingKind } from './protocol/messages';
import { CalibrationController } from './page/controllers/calibration';
import { CourseController } from './page/controllers/course';
import { NavigationController } from './page/controllers/navigation';
import { BrowserInfo } from './page/controllers/browser-info';
import { PositionController } from './page/controllers/position';
import { RecorderController } from './page/controllers/recorder';
import { byId as $, screenAngleDeg } from './ui/dom';
import { metrics } from './page/metrics';
import { ReadingBatcher } from './page/reading-batcher';
import { SensorSupervisor } from './page/sensor-supervisor';
import { StatusBoard } from './page/status-board';
import { keepScreenOn } from './page/wake-lock';
import { WorkerClient, type WorkerLike } from './page/worker-client';
import { DiagnosticsView } from './ui/diagnostics-view';
import { HeaderStatus } from './ui/header-status';
import { RoseView } from './ui/rose';

const board = new StatusBoard($('status'));
/** The frame loop's state (below); here, before anything can ask for a frame. */
let frameQueued = false;
let lastFrameMs = 0;
const rose = new RoseView(
  {
    dial: $('dial'),
    ticks: $('ticks'),
    labels: $('labels'),
    heading: $('heading'),
    digits: $('heading-digits'),
    cardinal: $('heading-cardinal'),
    north: $('heading-north'),
    details: $('details'),
    warnings: $('warnings'),
    bearing: $('bearing'),
    bearingMark: $('bearing-mark'),
    spoken: $('spoken'),
    destinationMark: $('destination-mark'),
    sunMark: $('sun-mark'),
    moonMark: $('moon-mark'),
    level: $('level'),
    bubble: $('level-bubble'),
  },
  matchMedia('(prefers-reduced-motion: reduce)').matches,
  () => wantFrame(),
);
const header = new HeaderStatus($('header-status'));
const lockButton = $<HTMLButtonElement>('lock');
const diagnosticsDialog = $<HTMLDialogElement>('diagnostics');
const diagnostics = new DiagnosticsView($('diagnostics-canvas'), $('diagnostics-summary'));
let expectedFieldUt: number | null = null;

// ---- Worker
let lastAppliedTMs = -Infinity;
const onWorkerMessage = metrics.timed((m: FromWorker) => {
  if (m.type === 'state') {
    rose.update(m.state);
    if (m.state.source !== 'none' && m.state.source !== 'gnss') sensors.showFused(m.state.fused);
    calibration.show(m.state);
    diagnostics.add(m.state, performance.now());
    course.show(m.state);
    navigation.show(m.state);
    sensors.poseHint(m.state);
    expectedFieldUt = m.state.expectedFieldUt;
    const shown = rose.shown() !== null;
    header.show(m.state, shown, sensors.failure);
    if (lockButton.getAttribute('aria-pressed') !== 'true') lockButton.disabled = !shown;
    if (shown) metrics.firstHeading();
    if (m.state.tMs !== lastAppliedTMs) {
      lastAppliedTMs = m.state.tMs;
      metrics.applied(m.state.tMs);
      wantFrame();
    }
  } else if (m.type === 'calibration') {
    calibration.found(m.calibration);
    navigation.calibrationChanged();
  } else if (m.type === 'error') {
    board.say('app', m.message);
  }
});
const client = new WorkerClient(
  () => new Worker(new URL('./worker/compass.worker.ts', import.meta.url), { type: 'module' }) as unknown as WorkerLike,
  onWorkerMessage,
);

// ---- Readings, and the controllers that use them
const readings = new ReadingBatcher((buf, count) => client.send({ type: 'readings', readings: buf, count }, [buf.buffer]));
const push = metrics.timed(readings.push);
const sensors = new SensorSupervisor({ source: $('source'), flagTip: $('flag-tip'), start: $('start') }, board, {
  sink: push,
  stale: () => rose.setStale(true),
  live: () => rose.setStale(false),
  started: (s) => recorder.sourceStarted(s),
});
readings.listen(sensors.noteReading);
const calibration = new CalibrationController(client, board, () => navigation.calibrationChanged());
const course = new CourseController({ box: $('course'), text: $('course-text'), toggle: $('course-toggle') }, client);
const position = new PositionController(client, board, push);
const recorder = new RecorderController(readings, position, board);
function showLock(locked: boolean): void {
  lockButton.setAttribute('aria-pressed', String(locked));
  lockButton.textContent = locked ? 'Release bearing' : 'Lock bearing';
  if (locked) lockButton.disabled = false;
}
const navigation = new NavigationController(rose, position, board, {
  lock: (b) => {
    rose.lockBearing(b);
    showLock(b !== null);
  },
});
new BrowserInfo(sensors, readings);

const sendScreen = () => push(ReadingKind.Screen, performance.now(), screenAngleDeg(), 0, 0, 0);
sendScreen();
if (screen.orientation) screen.orientation.addEventListener('change', sendScreen);
else window.addEventListener('orientationchange', sendScreen);

$<HTMLButtonElement>('open-diagnostics').addEventListener('click', () => {
  diagnosticsDialog.showModal();
  wantFrame();
});
lockButton.addEventListener('click', () => showLock(rose.toggleLock()));
$<SVGElement>('rose').addEventListener('click', () => {
  if (!lockButton.disabled) lockButton.click();
});

// ---- Frames only while something moves (the dial easing, the diagnostics plot, a new state to
// show), so that a still phone's compositor sleeps; the watchdogs for a silent sensor and a hung
// worker on a timer of their own, skipped while the page is hidden (its sensors are paused then).
function wantFrame(): void {
  if (frameQueued) return;
  frameQueued = true;
  lastFrameMs = performance.now();
  requestAnimationFrame(frame);
}
function frame(nowMs: number): void {
  frameQueued = false;
  const t0 = performance.now();
  const moving = rose.frame(Math.max(0, nowMs - lastFrameMs));
  if (diagnosticsDialog.open) diagnostics.draw(t0, expectedFieldUt);
  metrics.frame(performance.now() - t0);
  if (moving || diagnosticsDialog.open) wantFrame();
  lastFrameMs = nowMs;
}
const WATCHDOG_MS = 100;
setInterval(() => {
  if (document.hidden) return;
  metrics.restarted(client.restarts);
  client.check();
  sensors.check(performance.now());
  if (sensors.failure) header.show(rose.state(), false, sensors.failure);
}, WATCHDOG_MS);
wantFrame();

void Promise.race([calibration.storedRead, new Promise((resolve) => setTimeout(resolve, 1000))]).then(() => readings.open());
sensors.start();
position.watch();
keepScreenOn((state) => {
  document.body.dataset.wakeLock = state;
});

const updateServiceWorker = registerSW({
  immediate: true,
  onNeedRefresh() {
    $<HTMLElement>('update').hidden = false;
  },
  onOfflineReady() {
    document.body.dataset.offlineReady = 'true';
  },
});
$<HTMLButtonElement>('reload').addEventListener('click', () => {
  void updateServiceWorker(true);
});
