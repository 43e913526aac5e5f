/**
 * The page: sensors → batched readings → worker → state → rose. It owns the browser APIs the
 * worker cannot have (sensors, geolocation, storage, wake lock, service worker) and no maths.
 * Keep this bundle small: the engine lives in the worker.
 */
import { registerSW } from 'virtual:pwa-register';
import { type DrawState as FromWorkerState, type FromWorker, READING_STRIDE, ReadingKind } from './protocol/messages';
import { metrics } from './page/metrics';
import { type StoredPosition, browserStorage, loadManualDeclination, loadPosition, saveManualDeclination, savePosition } from './page/stored-settings';
import { keepScreenOn } from './page/wake-lock';
import { WorkerClient, type WorkerLike } from './page/worker-client';
import { NO_SENSOR, chooseSource, detectCandidates, needsTap } from './sensors/choose-source';
import { type ReadingSink, type RunningSource, SourceFailure, type SourceId } from './sensors/source';
import { CalibrationView } from './ui/calibration-view';
import { RoseView, buildTicks } from './ui/rose';
import { deviceKey, forgetCalibration, loadCalibration, MAX_CALIBRATION_FILE_BYTES, parseImport, saveCalibration, toStored } from './page/calibration-store';
import type { MagCalibration } from './core/calibration/model';
import { del as idbDel, get as idbGet, set as idbSet } from 'idb-keyval';
import { type ChunkStore, type RecordingHeader, TraceRecorder, assemble, discard, unfinished } from './page/recorder';
import { DiagnosticsView } from './ui/diagnostics-view';
import { wireSettings } from './ui/settings';

const $ = <T extends Element>(id: string) => document.getElementById(id) as unknown as T;

// ---- Messages: one line per topic, most important first.
const topics = ['sensor', 'position', 'calibration', 'storage', 'app'] as const;
const board = new Map<(typeof topics)[number], string>();
function say(topic: (typeof topics)[number], text: string | null): void {
  if (text) board.set(topic, text); else board.delete(topic);
  $<HTMLElement>('status').textContent = topics.map((t) => board.get(t)).filter(Boolean).join(' ');
}

// ---- Drawing
const rose = new RoseView({
  dial: $('dial'), heading: $('heading'), digits: $('heading-digits'), cardinal: $('heading-cardinal'),
  details: $('details'), warnings: $('warnings'), bearing: $('bearing'), bearingMark: $('bearing-mark'), spoken: $('spoken'),
}, matchMedia('(prefers-reduced-motion: reduce)').matches);
buildTicks($('ticks'));
const lockButton = $<HTMLButtonElement>('lock');

// ---- Calibration screen
const calibrationDialog = $<HTMLDialogElement>('calibration');
const calibrationView = new CalibrationView({
  front: $('coverage-front'), back: $('coverage-back'), progress: $('calibration-progress'),
  instructions: $('calibration-instructions'), result: $('calibration-result'),
});
let currentCalibration: MagCalibration | null = null;
const diagnosticsDialog = $<HTMLDialogElement>('diagnostics');
const diagnostics = new DiagnosticsView($('diagnostics-canvas'), $('diagnostics-summary'));
let expectedFieldUt: number | null = null;

// ---- GNSS course: offered when moving fast, or shown instead of the compass in vehicle mode.
let courseMode: 'offer' | 'vehicle' = 'offer';
function showCourse(st: FromWorkerState): void {
  const el = $<HTMLElement>('course');
  const shown = st.source === 'gnss' || st.gnssCourseDeg !== null;
  el.hidden = !shown;
  if (!shown) return;
  const kmh = st.gnssSpeedMps === null ? '' : `Moving at ${Math.round(st.gnssSpeedMps * 3.6)} km/h · `;
  const diff = st.courseDifferenceDeg === null ? '' : ` · the compass differs by ${Math.round(Math.abs(st.courseDifferenceDeg))}°`;
  $<HTMLElement>('course-text').textContent = st.source === 'gnss'
    ? `${kmh}showing the GNSS course (vehicle mode)`
    : `${kmh}GNSS course ${Math.round(st.gnssCourseDeg!) % 360}°${diff}`;
  el.dataset.difference = st.courseDifferenceDeg === null ? '' : st.courseDifferenceDeg.toFixed(1);
  $<HTMLButtonElement>('course-toggle').textContent = courseMode === 'vehicle' ? 'Use the compass' : 'Use the GNSS course';
}
$<HTMLButtonElement>('course-toggle').addEventListener('click', () => {
  courseMode = courseMode === 'vehicle' ? 'offer' : 'vehicle';
  client.send({ type: 'course-mode', mode: courseMode });
});

// ---- Worker
let lastAppliedTMs = -Infinity;
const onWorkerMessage = metrics.timed((m: FromWorker) => {
  if (m.type === 'state') {
    rose.update(m.state);
    if (m.state.source !== 'none' && m.state.source !== 'gnss') showSource(m.state.fused);
    if (calibrationDialog.open) calibrationView.update(m.state);
    diagnostics.add(m.state, performance.now());
    showCourse(m.state);
    expectedFieldUt = m.state.expectedFieldUt;
    const shown = rose.shown() !== null;
    if (lockButton.getAttribute('aria-pressed') !== 'true') lockButton.disabled = !shown;
    if (shown) metrics.firstHeading();
    if (m.state.tMs !== lastAppliedTMs) { lastAppliedTMs = m.state.tMs; metrics.applied(m.state.tMs); }
  } else if (m.type === 'calibration') {
    // The background calibration found a better fit (the client keeps it for a restart): store it.
    currentCalibration = m.calibration;
    void saveCalibration(m.calibration).then((problem) => say('calibration', problem));
  } else if (m.type === 'error') {
    say('app', m.message);
  }
});
const client = new WorkerClient(
  () => new Worker(new URL('./worker/compass.worker.ts', import.meta.url), { type: 'module' }) as unknown as WorkerLike,
  onWorkerMessage,
);

// ---- Readings: gathered within one task, sent in a transferable buffer at the end of it.
let batch = new Float64Array(16 * READING_STRIDE);
let count = 0;
let flushQueued = false;
let recorder: TraceRecorder | null = null;
let lastReadingMs = performance.now();
/** The running source has gone quiet (see the frame loop). */
let silent = false;
const HINT = 'Hold the phone flat, or upright to aim the camera.';
/**
 * Readings wait for the stored calibration to reach the worker (IndexedDB answers in
 * milliseconds; a second at most), so the first heading drawn is already a calibrated one; the
 * sensors start meanwhile, and nothing read is lost.
 */
let calibrationSettled = false;
function flush(): void {
  flushQueued = false;
  if (count === 0 || !calibrationSettled) return;
  const buf = batch;
  const capacity = buf.length; // read before the transfer detaches it
  client.send({ type: 'readings', readings: buf, count }, [buf.buffer]);
  batch = new Float64Array(capacity);
  count = 0;
}
const push: ReadingSink = metrics.timed((kind, tMs, a, b, c, d) => {
  if ((count + 1) * READING_STRIDE > batch.length) {
    const bigger = new Float64Array(batch.length * 2);
    bigger.set(batch);
    batch = bigger;
  }
  const o = count * READING_STRIDE;
  batch[o] = kind; batch[o + 1] = tMs; batch[o + 2] = a; batch[o + 3] = b; batch[o + 4] = c; batch[o + 5] = d;
  count++;
  recorder?.reading(kind, tMs, a, b, c, d);
  // Only a reading that moves the heading proves the compass is alive (an accelerometer alone is not).
  if (kind !== ReadingKind.Screen && kind !== ReadingKind.Accelerometer && kind !== ReadingKind.Gyroscope && kind !== ReadingKind.Course) {
    lastReadingMs = performance.now();
    metrics.received(tMs);
    if (silent) { silent = false; say('sensor', HINT); }
  }
  if (!flushQueued) { flushQueued = true; queueMicrotask(flush); }
});

function screenAngle(): number {
  const a = screen.orientation?.angle ?? (window as { orientation?: number }).orientation ?? 0;
  return ((Math.round(a / 90) * 90) % 360 + 360) % 360;
}
const sendScreen = () => push(ReadingKind.Screen, performance.now(), screenAngle(), 0, 0, 0);
sendScreen();
if (screen.orientation) screen.orientation.addEventListener('change', sendScreen);
else window.addEventListener('orientationchange', sendScreen);

// ---- Position and declination
const storage = browserStorage();
let position: StoredPosition | null = null;
let lastSavedMs = -Infinity;
function usePosition(p: StoredPosition, save: boolean): void {
  position = p;
  // The model wants today's date, whenever the fix was taken.
  client.send({ type: 'position', latDeg: p.latDeg, lonDeg: p.lonDeg, altKm: p.altKm, epochMs: Date.now() });
  if (save && (p.source === 'manual' || Date.now() - lastSavedMs > 60_000)) {
    lastSavedMs = Date.now();
    say('storage', savePosition(storage, p));
  }
}
const storedPosition = loadPosition(storage);
const storedDeclination = loadManualDeclination(storage);
say('storage', storedPosition.problem ?? storedDeclination.problem);
if (storedPosition.value) usePosition(storedPosition.value, false);
if (storedDeclination.value !== null) client.send({ type: 'manual-declination', declinationDeg: storedDeclination.value });

const day = (ms: number) => new Date(ms).toISOString().slice(0, 10);
function describePosition(): string {
  if (!position) return 'No position yet: the compass shows magnetic north until it has one.';
  const where = `${position.latDeg.toFixed(3)}°, ${position.lonDeg.toFixed(3)}°`;
  return position.source === 'gps' ? `Position from location services: ${where} (${day(position.fixMs)}).` : `Position entered by hand: ${where}.`;
}

let lastFix: GeolocationPosition | null = null;
function watchPosition(): void {
  if (!('geolocation' in navigator)) {
    if (!position) say('position', 'No location on this device: showing magnetic north. Set a position or declination with ⚙.');
    return;
  }
  navigator.geolocation.watchPosition(
    (p) => {
      say('position', null);
      lastFix = p;
      push(ReadingKind.Course, performance.now(), p.coords.speed ?? NaN, p.coords.heading ?? NaN, 0, 0);
      recorder?.position(performance.now(), p.coords.latitude, p.coords.longitude, p.coords.accuracy, p.coords.speed, p.coords.heading);
      usePosition({ latDeg: p.coords.latitude, lonDeg: p.coords.longitude, altKm: (p.coords.altitude ?? 0) / 1000, fixMs: p.timestamp, source: 'gps' }, true);
    },
    (err) => {
      // Code 2 (unavailable) and 3 (timeout) are often passing; the watch stays.
      const fallback = position ? `using the ${position.source === 'gps' ? `position from ${day(position.fixMs)}` : 'position entered by hand'}.` : 'showing magnetic north. Allow location, or set a position or declination with ⚙.';
      if (err.code === 1) say('position', `Location refused: ${fallback}`);
      else if (!position) say('position', `No location fix yet: ${fallback}`);
    },
    { enableHighAccuracy: false, maximumAge: 60_000, timeout: 30_000 },
  );
}

wireSettings({
  describePosition,
  setPosition(latDeg, lonDeg) {
    say('position', null);
    usePosition({ latDeg, lonDeg, altKm: 0, fixMs: Date.now(), source: 'manual' }, true);
  },
  setDeclination(declinationDeg) {
    client.send({ type: 'manual-declination', declinationDeg });
    say('storage', saveManualDeclination(storage, declinationDeg));
  },
});

/** Hands a file to the browser's download (the URL is freed once the download has surely begun). */
function saveFile(blob: Blob, name: string): void {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 30_000);
}

// ---- Calibration: stored, reset, exported, imported
const storedCalibrationRead = loadCalibration().then((r) => {
  if (r.calibration) {
    currentCalibration = r.calibration;
    client.setCalibration(r.calibration);
  }
  say('calibration', r.message);
}, () => {});
const calibrationError = $<HTMLElement>('calibration-error');
$<HTMLButtonElement>('open-calibration').addEventListener('click', () => {
  calibrationError.textContent = '';
  client.send({ type: 'guided', on: true });
  calibrationDialog.showModal();
});
calibrationDialog.addEventListener('close', () => client.send({ type: 'guided', on: false }));
$<HTMLButtonElement>('calibration-reset').addEventListener('click', () => {
  currentCalibration = null;
  client.setCalibration(null);
  // Said once storage has forgotten it too: an app closed at once after Reset starts afresh.
  void forgetCalibration().then((problem) => say('calibration', problem ?? 'Calibration reset: turn the phone through many orientations to calibrate afresh.'));
});
$<HTMLButtonElement>('calibration-export').addEventListener('click', () => {
  if (!currentCalibration) { calibrationError.textContent = 'There is no calibration to export yet.'; return; }
  const blob = new Blob([JSON.stringify(toStored(currentCalibration), null, 2)], { type: 'application/json' });
  saveFile(blob, `compass-calibration-${new Date().toISOString().slice(0, 10)}.json`);
});
const importInput = $<HTMLInputElement>('calibration-import');
$<HTMLButtonElement>('calibration-import-button').addEventListener('click', () => importInput.click());
importInput.addEventListener('change', async () => {
  const file = importInput.files?.[0];
  importInput.value = '';
  if (!file) return;
  // Refuse a large file before reading it: nothing a calibration needs is that big.
  const r = file.size > MAX_CALIBRATION_FILE_BYTES
    ? { calibration: null, message: `${file.name} is too large to be a calibration (${file.size} bytes).` }
    : parseImport(await file.text(), file.name);
  calibrationError.textContent = r.calibration ? '' : r.message ?? '';
  if (!r.calibration) return;
  currentCalibration = r.calibration;
  client.setCalibration(r.calibration);
  say('calibration', r.message);
  say('calibration', (await saveCalibration(r.calibration)) ?? r.message);
});

// ---- Diagnostics
$<HTMLButtonElement>('open-diagnostics').addEventListener('click', () => diagnosticsDialog.showModal());

// ---- Recorder: chunks go to IndexedDB as they fill, so nothing is lost if the page goes away.
const chunkStore: ChunkStore = { put: (k, v) => idbSet(k, v), get: (k) => idbGet(k), del: (k) => idbDel(k) };
const recordButton = $<HTMLButtonElement>('record');
const recordDone = $<HTMLDialogElement>('record-done');
let finishedBlob: Blob | null = null;
let finishedHeader: RecordingHeader | null = null;
let flushTimer = 0;
const megabytes = (b: number) => `${(b / 1e6).toFixed(b < 1e6 ? 2 : 1)} MB`;
function showFinished(header: RecordingHeader, blob: Blob, note = ''): void {
  finishedBlob = blob;
  finishedHeader = header;
  $<HTMLElement>('record-summary').textContent = `${note}${megabytes(blob.size)}, ${header.keepPosition ? 'with' : 'without'} your position.`;
  const file = new File([blob], fileName(header), { type: 'application/json' });
  $<HTMLElement>('record-share').hidden = !(navigator.canShare?.({ files: [file] }));
  $<HTMLElement>('record-error').textContent = '';
  recordDone.showModal();
}
const fileName = (h: RecordingHeader) => `compass-${h.startedAtIso.slice(0, 19).replace(/[:T]/g, '-')}.trace.json`;
recordButton.addEventListener('click', async () => {
  if (!recorder) { ($<HTMLInputElement>('record-position')).checked = false; $<HTMLDialogElement>('record-start').showModal(); return; }
  const rec = recorder;
  recorder = null;
  clearInterval(flushTimer);
  recordButton.dataset.recording = 'false';
  recordButton.textContent = '● Record';
  try {
    showFinished(rec.header, await rec.finish());
  } catch {
    say('app', 'The recording could not be read back from storage; it is kept there and offered again on the next start.');
  }
});
$<HTMLDialogElement>('record-start').addEventListener('close', async () => {
  if ($<HTMLDialogElement>('record-start').returnValue !== 'start') return;
  const keep = $<HTMLInputElement>('record-position').checked;
  const fix = lastFix?.coords;
  const header: RecordingHeader = {
    id: `${Date.now().toString(36)}`, startedAtIso: new Date().toISOString(), t0Ms: performance.now(), keepPosition: keep,
    device: deviceKey(), userAgent: navigator.userAgent,
    location: keep && fix ? { lat: fix.latitude, lon: fix.longitude, altKm: (fix.altitude ?? 0) / 1000, accuracyM: fix.accuracy } : null,
  };
  try {
    recorder = await TraceRecorder.start(header, chunkStore);
  } catch {
    say('app', 'Recording needs storage on this phone, and it is full or blocked.');
    return;
  }
  recordButton.dataset.recording = 'true';
  // The screen angle at the start, so the trace knows it.
  recorder.reading(ReadingKind.Screen, performance.now(), screenAngle(), 0, 0);
  flushTimer = window.setInterval(() => {
    if (!recorder) return;
    void recorder.flush();
    const i = recorder.info();
    recordButton.textContent = `■ Stop · ${Math.floor(i.seconds / 60)}:${String(Math.floor(i.seconds % 60)).padStart(2, '0')} · ${megabytes(i.bytes)}`;
  }, 1000);
  recordButton.textContent = '■ Stop · 0:00';
});
document.addEventListener('visibilitychange', () => { if (document.visibilityState === 'hidden') void recorder?.flush(); });
$<HTMLButtonElement>('record-save').addEventListener('click', () => {
  if (!finishedBlob || !finishedHeader) return;
  saveFile(finishedBlob, fileName(finishedHeader));
  // Saved: the chunks are no longer needed (the file is in memory until the dialog closes).
  void discard(finishedHeader, chunkStore).catch(() => {});
});
$<HTMLButtonElement>('record-share').addEventListener('click', async () => {
  if (!finishedBlob || !finishedHeader) return;
  try {
    await navigator.share({ files: [new File([finishedBlob], fileName(finishedHeader), { type: 'application/json' })], title: 'Compass trace' });
  } catch (e) {
    if ((e as Error).name !== 'AbortError') $<HTMLElement>('record-error').textContent = 'Sharing failed; save the file instead.';
  }
});
$<HTMLButtonElement>('record-discard').addEventListener('click', async () => {
  if (finishedHeader) await discard(finishedHeader, chunkStore).catch(() => {});
  finishedBlob = null;
  finishedHeader = null;
  recordDone.close();
});
void unfinished(chunkStore).then(async (h) => {
  if (!h) return;
  showFinished(h, await assemble(h, chunkStore), 'A recording was left unfinished; here is what was saved: ');
}).catch(() => {});

// ---- Sensors
const SOURCE_NAMES: Record<SourceId, string> = {
  magnetometer: 'Magnetometer + accelerometer',
  'absolute-orientation': 'Phone orientation sensor',
  deviceorientationabsolute: 'Device orientation',
  webkit: 'iOS compass',
};
let running: RunningSource | null = null;
let lastRestartMs = -Infinity;
let shownFused: boolean | null = null;

/** The top line: which path runs, and whether the gyroscope is fused into it. */
function showSource(fused: boolean): void {
  if (!running || fused === shownFused) return;
  shownFused = fused;
  $<HTMLElement>('source').textContent = `${SOURCE_NAMES[running.id]}${fused ? ' + gyroscope' : ''}`;
}

function sourceStarted(s: RunningSource): void {
  running = s;
  shownFused = null;
  // A trace holds the raw field, or the platform's orientation as a quaternion; iOS's compass heading has no stream.
  recordButton.disabled = s.id === 'webkit';
  recordButton.title = s.id === 'webkit' ? 'iOS gives a page its compass heading, not an attitude a trace can hold' : '';
  lastReadingMs = performance.now();
  showSource(false);
  // The flag that unlocks the raw magnetometer is worth a mention, never a requirement.
  $<HTMLElement>('flag-tip').hidden = s.id === 'magnetometer' || !('AbsoluteOrientationSensor' in window);
  silent = false;
  say('sensor', HINT);
}
function sourceFailed(f: unknown): void {
  running = null;
  rose.setStale(true);
  const kind = f instanceof SourceFailure ? f.kind : 'unavailable';
  $<HTMLElement>('source').textContent = kind === 'denied' ? 'Sensors not allowed' : kind === 'policy' ? 'Sensors blocked' : 'No compass sensor';
  say('sensor', f instanceof SourceFailure ? f.message : NO_SENSOR().message);
}
const hooks = {
  sink: push,
  onFault(f: SourceFailure) {
    running?.stop();
    running = null;
    rose.setStale(true);
    if (f.kind === 'denied') { sourceFailed(f); return; }
    say('sensor', `${f.message} Trying again…`);
    setTimeout(startSensors, 1000);
  },
};

function startSensors(): void {
  lastRestartMs = performance.now();
  if (!isSecureContext) {
    sourceFailed(new SourceFailure('policy', 'The compass sensors need a secure connection: open this app at its https:// address.'));
    return;
  }
  const candidates = detectCandidates();
  if (candidates.length === 0) { sourceFailed(NO_SENSOR()); return; }
  const begin = () => chooseSource(candidates, hooks).then(({ source }) => sourceStarted(source), sourceFailed);
  if (needsTap(candidates) && !running) {
    // iOS asks for motion access only from a tap, so the tap starts the compass.
    const button = $<HTMLButtonElement>('start');
    button.hidden = false;
    say('sensor', 'Tap “Start compass” to allow the compass.');
    button.onclick = () => { button.hidden = true; say('sensor', 'Starting…'); void begin(); };
    return;
  }
  say('sensor', 'Looking for a compass sensor…');
  void begin();
}

lockButton.addEventListener('click', () => {
  const locked = rose.toggleLock();
  lockButton.setAttribute('aria-pressed', String(locked));
  lockButton.textContent = locked ? 'Release bearing' : 'Lock bearing';
});
$<SVGElement>('rose').addEventListener('click', () => { if (!lockButton.disabled) lockButton.click(); });

document.addEventListener('visibilitychange', () => {
  // Hidden pages get no readings: that is not a sensor failure.
  if (document.visibilityState === 'visible') lastReadingMs = performance.now();
});

// ---- The frame loop: easing, and the watchdogs for a silent sensor and a hung worker.
const SENSOR_SILENT_MS = 2500;
let lastFrameMs = performance.now();
function frame(nowMs: number): void {
  const t0 = performance.now();
  metrics.restarted(client.restarts);
  client.check();
  if (running && document.visibilityState === 'visible' && t0 - lastReadingMs > SENSOR_SILENT_MS) {
    if (!silent) {
      silent = true;
      rose.setStale(true);
      say('sensor', 'The compass sensor stopped sending readings. Restarting it…');
    }
    if (t0 - lastRestartMs > 10_000) {
      running.stop();
      running = null;
      startSensors();
    }
  }
  rose.frame(nowMs - lastFrameMs);
  if (diagnosticsDialog.open) diagnostics.draw(t0, expectedFieldUt);
  lastFrameMs = nowMs;
  metrics.frame(performance.now() - t0);
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

void Promise.race([storedCalibrationRead, new Promise((resolve) => setTimeout(resolve, 1000))]).then(() => { calibrationSettled = true; flush(); });
startSensors();
watchPosition();
keepScreenOn((state) => { document.body.dataset.wakeLock = state; });

const updateServiceWorker = registerSW({
  immediate: true,
  onNeedRefresh() { $<HTMLElement>('update').hidden = false; },
  onOfflineReady() { document.body.dataset.offlineReady = 'true'; },
});
$<HTMLButtonElement>('reload').addEventListener('click', () => { void updateServiceWorker(true); });
