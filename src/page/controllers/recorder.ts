/**
 * Recording a trace: started from a dialog (with or without the position), shown as it grows,
 * offered to save or share when stopped. Chunks go to IndexedDB as they fill, so nothing is lost
 * if the page goes away; an unfinished recording is offered again on the next start.
 */
import { del as idbDel, get as idbGet, set as idbSet } from 'idb-keyval';
import { ReadingKind } from '../../protocol/messages';
import type { RunningSource } from '../../sensors/source';
import { deviceKey } from '../calibration-store';
import { byId, saveFile, screenAngleDeg } from '../dom';
import { type ChunkStore, type RecordingHeader, TraceRecorder, assemble, discard, unfinished } from '../recorder';
import type { ReadingBatcher } from '../reading-batcher';
import type { PositionController } from './position';
import type { StatusBoard } from '../status-board';

/** How often the chunks are written and the button's time and size refreshed. */
const FLUSH_EVERY_MS = 1000;
const megabytes = (b: number) => `${(b / 1e6).toFixed(b < 1e6 ? 2 : 1)} MB`;
const fileName = (h: RecordingHeader) => `compass-${h.startedAtIso.slice(0, 19).replace(/[:T]/g, '-')}.trace.json`;

export class RecorderController {
  private recorder: TraceRecorder | null = null;
  private finishedBlob: Blob | null = null;
  private finishedHeader: RecordingHeader | null = null;
  private flushTimer = 0;
  private readonly store: ChunkStore = { put: (k, v) => idbSet(k, v), get: (k) => idbGet(k), del: (k) => idbDel(k) };
  private readonly button = byId<HTMLButtonElement>('record');
  private readonly startDialog = byId<HTMLDialogElement>('record-start');
  private readonly doneDialog = byId<HTMLDialogElement>('record-done');

  constructor(readings: ReadingBatcher, private readonly position: PositionController, private readonly board: StatusBoard) {
    readings.listen((kind, tMs, a, b, c, d) => this.recorder?.reading(kind, tMs, a, b, c, d));
    position.listen((p) => this.recorder?.position(performance.now(), p.coords.latitude, p.coords.longitude, p.coords.accuracy, p.coords.speed, p.coords.heading));
    this.button.addEventListener('click', () => { if (this.recorder) void this.stop(); else this.askToStart(); });
    this.startDialog.addEventListener('close', () => { if (this.startDialog.returnValue === 'start') void this.start(); });
    document.addEventListener('visibilitychange', () => { if (document.visibilityState === 'hidden') void this.recorder?.flush(); });
    byId<HTMLButtonElement>('record-save').addEventListener('click', () => this.save());
    byId<HTMLButtonElement>('record-share').addEventListener('click', () => void this.share());
    byId<HTMLButtonElement>('record-discard').addEventListener('click', () => void this.discard());
    void unfinished(this.store).then(async (h) => {
      if (!h) return;
      this.showFinished(h, await assemble(h, this.store), 'A recording was left unfinished; here is what was saved: ');
    }).catch(() => {});
  }

  /** A trace holds the raw field, or the platform's orientation as a quaternion; iOS's compass heading has no stream. */
  sourceStarted(s: RunningSource): void {
    this.button.disabled = s.id === 'webkit';
    this.button.title = s.id === 'webkit' ? 'iOS gives a page its compass heading, not an attitude a trace can hold' : '';
  }

  private askToStart(): void {
    byId<HTMLInputElement>('record-position').checked = false;
    this.startDialog.showModal();
  }

  private async start(): Promise<void> {
    const keep = byId<HTMLInputElement>('record-position').checked;
    const fix = this.position.lastFix?.coords;
    const header: RecordingHeader = {
      id: `${Date.now().toString(36)}`, startedAtIso: new Date().toISOString(), t0Ms: performance.now(), keepPosition: keep,
      device: deviceKey(), userAgent: navigator.userAgent,
      location: keep && fix ? { lat: fix.latitude, lon: fix.longitude, altKm: (fix.altitude ?? 0) / 1000, accuracyM: fix.accuracy } : null,
    };
    try {
      this.recorder = await TraceRecorder.start(header, this.store);
    } catch {
      this.board.say('app', 'Recording needs storage on this phone, and it is full or blocked.');
      return;
    }
    this.button.dataset.recording = 'true';
    // The screen angle at the start, so the trace knows it.
    this.recorder.reading(ReadingKind.Screen, performance.now(), screenAngleDeg(), 0, 0);
    this.flushTimer = window.setInterval(() => {
      if (!this.recorder) return;
      void this.recorder.flush();
      const i = this.recorder.info();
      this.button.textContent = `■ Stop · ${Math.floor(i.seconds / 60)}:${String(Math.floor(i.seconds % 60)).padStart(2, '0')} · ${megabytes(i.bytes)}`;
    }, FLUSH_EVERY_MS);
    this.button.textContent = '■ Stop · 0:00';
  }

  private async stop(): Promise<void> {
    const rec = this.recorder!;
    this.recorder = null;
    clearInterval(this.flushTimer);
    this.button.dataset.recording = 'false';
    this.button.textContent = '● Record';
    try {
      this.showFinished(rec.header, await rec.finish());
    } catch {
      this.board.say('app', 'The recording could not be read back from storage; it is kept there and offered again on the next start.');
    }
  }

  private showFinished(header: RecordingHeader, blob: Blob, note = ''): void {
    this.finishedBlob = blob;
    this.finishedHeader = header;
    byId<HTMLElement>('record-summary').textContent = `${note}${megabytes(blob.size)}, ${header.keepPosition ? 'with' : 'without'} your position.`;
    const file = new File([blob], fileName(header), { type: 'application/json' });
    byId<HTMLElement>('record-share').hidden = !(navigator.canShare?.({ files: [file] }));
    byId<HTMLElement>('record-error').textContent = '';
    this.doneDialog.showModal();
  }

  private save(): void {
    if (!this.finishedBlob || !this.finishedHeader) return;
    saveFile(this.finishedBlob, fileName(this.finishedHeader));
    byId<HTMLElement>('record-summary').textContent = `Saved as ${fileName(this.finishedHeader)} (${megabytes(this.finishedBlob.size)}). You can close this now.`;
    // Saved: the chunks are no longer needed (the file is in memory until the dialog closes).
    void discard(this.finishedHeader, this.store).catch(() => {});
  }

  private async share(): Promise<void> {
    if (!this.finishedBlob || !this.finishedHeader) return;
    try {
      await navigator.share({ files: [new File([this.finishedBlob], fileName(this.finishedHeader), { type: 'application/json' })], title: 'Compass trace' });
    } catch (e) {
      if ((e as Error).name !== 'AbortError') byId<HTMLElement>('record-error').textContent = 'Sharing failed; save the file instead.';
    }
  }

  private async discard(): Promise<void> {
    if (this.finishedHeader) await discard(this.finishedHeader, this.store).catch(() => {});
    this.finishedBlob = null;
    this.finishedHeader = null;
    this.doneDialog.close();
  }
}
