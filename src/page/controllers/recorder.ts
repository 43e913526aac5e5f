/**
 * Recording a trace: started from a dialog (with or without the position), shown as it grows,
 * offered to save or share when stopped. Chunks go to IndexedDB as they fill, so nothing is lost
 * if the page goes away; an unfinished recording is offered again on the next start, saying
 * what it holds and what it lacks. While storage refuses (full), the rows wait in memory, the
 * writer tries again, and the status line says how much is not yet saved.
 */
import { del as idbDel, get as idbGet, keys as idbKeys, set as idbSet } from 'idb-keyval';
import { ReadingKind } from '../../protocol/messages';
import type { RunningSource } from '../../sensors/source';
import { clock } from '../../ui/clock';
import type { LostSpan } from '../recording-summary';
import { deviceKey } from '../calibration-store';
import { byId, saveFile, screenAngleDeg } from '../../ui/dom';
import { CURRENT_KEY, type ChunkStore, MAX_UNSAVED_BYTES, type RecordingHeader, TraceRecorder } from '../trace-recording';
import type { ReadingBatcher } from '../reading-batcher';
import type { PositionController } from './position';
import type { StatusBoard } from '../status-board';

/** How often the chunks are written and the button's time and size refreshed. */
const FLUSH_EVERY_MS = 1000;
/** "Storage works again" stays this long. */
const RECOVERED_NOTE_MS = 5000;
/**
 * While storage refuses, the part not yet saved is noted here (localStorage: synchronous, so it
 * is written even as the page goes away), so that a recording offered after a reload can say
 * what never reached storage.
 */
const LOST_NOTE_KEY = 'compass.recording.unsaved';
type RecordingFiles = typeof import('../recording-lazy');
const megabytes = (b: number) => `${(b / 1e6).toFixed(b < 1e6 ? 2 : 1)} MB`;
const fileName = (h: RecordingHeader) => `compass-${h.startedAtIso.slice(0, 19).replace(/[:T]/g, '-')}.trace.json`;

interface Finished {
  header: RecordingHeader;
  blob: Blob;
  rec: TraceRecorder | null;
}

export class RecorderController {
  private recorder: TraceRecorder | null = null;
  private finished: Finished | null = null;
  private flushTimer = 0;
  private troubled = false;
  private recoveredUntilMs = 0;
  private files: Promise<RecordingFiles> | null = null;
  private readonly store: ChunkStore = { put: (k, v) => idbSet(k, v), get: (k) => idbGet(k), del: (k) => idbDel(k), keys: () => idbKeys() };
  private readonly button = byId<HTMLButtonElement>('record');
  private readonly startDialog = byId<HTMLDialogElement>('record-start');
  private readonly doneDialog = byId<HTMLDialogElement>('record-done');

  constructor(
    readings: ReadingBatcher,
    private readonly position: PositionController,
    private readonly board: StatusBoard,
  ) {
    readings.listen((kind, tMs, a, b, c, d) => this.recorder?.reading(kind, tMs, a, b, c, d));
    position.listen((p) =>
      this.recorder?.position(performance.now(), p.coords.latitude, p.coords.longitude, p.coords.accuracy, p.coords.speed, p.coords.heading),
    );
    this.button.addEventListener('click', () => {
      if (this.recorder) void this.stop();
      else this.askToStart();
    });
    this.startDialog.addEventListener('close', () => {
      if (this.startDialog.returnValue === 'start') this.start();
    });
    document.addEventListener('visibilitychange', () => {
      if (document.visibilityState === 'hidden') void this.recorder?.flush();
    });
    byId<HTMLButtonElement>('record-save').addEventListener('click', () => this.save());
    byId<HTMLButtonElement>('record-share').addEventListener('click', () => void this.share());
    byId<HTMLButtonElement>('record-discard').addEventListener('click', () => void this.discard());
    void this.offerUnfinished();
  }

  /** Every source can be recorded: the raw field, the platform's orientation as a quaternion, iOS's compass heading as it is given. */
  sourceStarted(_s: RunningSource): void {
    this.button.disabled = false;
    this.button.title = '';
  }

  /** The file-building chunk, loaded once, when first needed. */
  private load(): Promise<RecordingFiles> {
    return (this.files ??= import('../recording-lazy').catch((e: unknown) => {
      this.files = null;
      throw e;
    }));
  }

  private async offerUnfinished(): Promise<void> {
    try {
      // Most starts have no unfinished recording: the file-building chunk is not loaded for them.
      if ((await this.store.get(CURRENT_KEY)) === undefined) return;
      const f = await this.load();
      const u = await f.unfinished(this.store);
      if (!u.header) {
        if (u.problem) this.board.say('recording', u.problem);
        return;
      }
      const a = await f.assemble(u.header, this.store);
      this.showFinished(
        { header: u.header, blob: a.blob, rec: null },
        'A recording was left unfinished; here is what was saved. ' +
          f.describeRecording(a, { keepPosition: u.header.keepPosition, unfinished: true, onlyInMemoryS: 0, lost: readLostNote(u.header.id) }),
      );
    } catch {
      this.board.say('recording', 'A recording left unfinished could not be read back from storage; it is kept there and offered again on the next start.');
    }
  }

  private askToStart(): void {
    byId<HTMLInputElement>('record-position').checked = false;
    this.startDialog.showModal();
  }

  private start(): void {
    const keep = byId<HTMLInputElement>('record-position').checked;
    const fix = this.position.lastFix?.coords;
    const header: RecordingHeader = {
      id: `${Date.now().toString(36)}`,
      startedAtIso: new Date().toISOString(),
      t0Ms: performance.now(),
      keepPosition: keep,
      device: deviceKey(),
      userAgent: navigator.userAgent,
      location: keep && fix ? { lat: fix.latitude, lon: fix.longitude, altKm: (fix.altitude ?? 0) / 1000, accuracyM: fix.accuracy } : null,
    };
    // Never refused for want of storage, nor kept waiting for it: the rows wait in memory until
    // it takes them, and the tick says so.
    this.recorder = new TraceRecorder(header, this.store);
    void this.recorder.flush();
    this.button.dataset.recording = 'true';
    // The screen angle at the start, so the trace knows it.
    this.recorder.reading(ReadingKind.Screen, performance.now(), screenAngleDeg(), 0, 0);
    clearInterval(this.flushTimer);
    this.flushTimer = window.setInterval(() => this.tick(), FLUSH_EVERY_MS);
    this.button.textContent = '■ Stop · 0:00';
    this.tick();
  }

  /** Every second while recording, and after Stop while storage still holds back part of it. */
  private tick(): void {
    const rec = this.recorder ?? this.finished?.rec ?? null;
    if (!rec) {
      clearInterval(this.flushTimer);
      return;
    }
    if (this.recorder) void this.recorder.flush();
    const i = rec.info();
    if (this.recorder) this.button.textContent = `■ Stop · ${clock(i.seconds)} · ${megabytes(i.bytes)}`;
    if (i.storageError) {
      this.troubled = true;
      const what = i.storageError === 'QuotaExceededError' ? 'Storage full' : `Storage refuses the recording (${i.storageError})`;
      const n = Math.ceil(i.unsavedSeconds);
      this.board.say(
        'recording',
        i.unsavedBytes >= MAX_UNSAVED_BYTES
          ? `${what}: ${n} s not yet saved, and memory is full too: new readings are not kept. Stop and save the recording.`
          : `${what}: ${n} s not yet saved, keeping them in memory and trying again.`,
      );
      writeLostNote(rec.header.id, { fromS: Math.max(0, i.seconds - i.unsavedSeconds), toS: i.seconds });
    } else if (this.troubled && i.unsavedSeconds <= FLUSH_EVERY_MS / 1000 + 1) {
      this.troubled = false;
      this.recoveredUntilMs = performance.now() + RECOVERED_NOTE_MS;
      this.board.say('recording', 'Storage works again: the recording is saved, nothing was lost.');
      clearLostNote();
    } else if (!this.troubled && this.recoveredUntilMs && performance.now() > this.recoveredUntilMs) {
      this.recoveredUntilMs = 0;
      this.board.say('recording', null);
    }
    if (!this.recorder && !i.storageError && i.unsavedBytes === 0 && !this.recoveredUntilMs) clearInterval(this.flushTimer);
  }

  private async stop(): Promise<void> {
    const rec = this.recorder!;
    this.recorder = null;
    this.button.dataset.recording = 'false';
    this.button.textContent = '● Record';
    try {
      // One more try now; what storage still refuses goes into the file from memory.
      const f = await this.load();
      const a = await f.finish(rec, this.store);
      const i = rec.info();
      this.showFinished(
        { header: rec.header, blob: a.blob, rec },
        `${f.describeRecording(a, { keepPosition: rec.header.keepPosition, unfinished: false, onlyInMemoryS: i.storageError ? i.unsavedSeconds : 0, lost: null })}`,
      );
    } catch {
      this.board.say('recording', 'The recording could not be read back from storage; it is kept there and offered again on the next start.');
    }
  }

  private showFinished(f: Finished, summary: string): void {
    this.finished = f;
    byId<HTMLElement>('record-summary').textContent = summary;
    const file = new File([f.blob], fileName(f.header), { type: 'application/json' });
    byId<HTMLElement>('record-share').hidden = !navigator.canShare?.({ files: [file] });
    byId<HTMLElement>('record-error').textContent = '';
    this.doneDialog.showModal();
  }

  private save(): void {
    const f = this.finished;
    if (!f) return;
    saveFile(f.blob, fileName(f.header));
    byId<HTMLElement>('record-summary').textContent = `Saved as ${fileName(f.header)} (${megabytes(f.blob.size)}). You can close this now.`;
    // Saved: the chunks are no longer needed (the file is in memory until the dialog closes).
    void this.forget(f);
  }

  private async share(): Promise<void> {
    const f = this.finished;
    if (!f) return;
    try {
      await navigator.share({ files: [new File([f.blob], fileName(f.header), { type: 'application/json' })], title: 'Compass trace' });
    } catch (e) {
      if ((e as Error).name !== 'AbortError') byId<HTMLElement>('record-error').textContent = 'Sharing failed; save the file instead.';
    }
  }

  private async discard(): Promise<void> {
    if (this.finished) await this.forget(this.finished);
    this.finished = null;
    this.doneDialog.close();
  }

  /** The writer stops first, so no chunk lands after its recording was deleted. */
  private async forget(f: Finished): Promise<void> {
    await f.rec?.close();
    if (this.finished === f) this.finished = { ...f, rec: null };
    await this.load()
      .then((m) => m.discard(f.header, this.store))
      .catch(() => {});
    clearLostNote();
    this.troubled = false;
    this.board.say('recording', null);
  }
}

function writeLostNote(id: string, span: LostSpan): void {
  try {
    localStorage.setItem(LOST_NOTE_KEY, JSON.stringify({ id, ...span }));
  } catch {
    /* storage refuses this too: the summary then says less */
  }
}

function clearLostNote(): void {
  try {
    localStorage.removeItem(LOST_NOTE_KEY);
  } catch {
    /* nothing to clear */
  }
}

/** The note for this recording, checked as any stored value is. */
function readLostNote(id: string): LostSpan | null {
  try {
    const v = JSON.parse(localStorage.getItem(LOST_NOTE_KEY) ?? 'null') as { id?: unknown; fromS?: unknown; toS?: unknown } | null;
    if (!v || v.id !== id || typeof v.fromS !== 'number' || typeof v.toS !== 'number') return null;
    if (!(v.fromS >= 0 && v.toS >= v.fromS && v.toS < 1e7)) return null;
    return { fromS: v.fromS, toS: v.toS };
  } catch {
    return null;
  }
}
