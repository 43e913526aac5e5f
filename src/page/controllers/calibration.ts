/**
 * The calibration the phone keeps: read from storage at start, replaced by the worker's better
 * fits, reset, exported and imported from the calibration screen.
 */
import type { MagCalibration } from '../../core';
import type { DrawState } from '../../protocol/messages';
import { CalibrationView } from '../../ui/calibration-view';
import { MAX_CALIBRATION_FILE_BYTES, forgetCalibration, loadCalibration, parseImport, saveCalibration, toStored } from '../calibration-store';
import { byId, saveFile } from '../../ui/dom';
import type { StatusBoard } from '../status-board';
import type { WorkerClient } from '../worker-client';

export class CalibrationController {
  private current: MagCalibration | null = null;
  private readonly dialog = byId<HTMLDialogElement>('calibration');
  private readonly error = byId<HTMLElement>('calibration-error');
  private readonly view = new CalibrationView({
    front: byId('coverage-front'),
    back: byId('coverage-back'),
    progress: byId('calibration-progress'),
    instructions: byId('calibration-instructions'),
    result: byId('calibration-result'),
  });
  /** Settles once the stored calibration (if any) has gone to the worker, or could not be read. */
  readonly storedRead: Promise<void>;

  /** `changed` is told whenever the user replaces the calibration (reset, import). */
  constructor(
    private readonly client: WorkerClient,
    private readonly board: StatusBoard,
    private readonly changed: () => void = () => {},
  ) {
    this.storedRead = loadCalibration().then(
      (r) => {
        if (r.calibration) this.use(r.calibration);
        board.say('calibration', r.message);
      },
      () => {},
    );
    byId<HTMLButtonElement>('open-calibration').addEventListener('click', () => {
      this.error.textContent = '';
      client.send({ type: 'guided', on: true });
      this.dialog.showModal();
    });
    this.dialog.addEventListener('close', () => client.send({ type: 'guided', on: false }));
    // Reset forgets a calibration that may have taken minutes of turning: it asks first.
    const ask = byId<HTMLElement>('calibration-reset-ask');
    byId<HTMLButtonElement>('calibration-reset').addEventListener('click', () => {
      ask.hidden = false;
      byId<HTMLButtonElement>('calibration-reset-cancel').focus();
    });
    byId<HTMLButtonElement>('calibration-reset-cancel').addEventListener('click', () => {
      ask.hidden = true;
    });
    byId<HTMLButtonElement>('calibration-reset-confirm').addEventListener('click', () => {
      ask.hidden = true;
      this.reset();
    });
    this.dialog.addEventListener('close', () => {
      ask.hidden = true;
    });
    byId<HTMLButtonElement>('calibration-export').addEventListener('click', () => this.export());
    const input = byId<HTMLInputElement>('calibration-import');
    byId<HTMLButtonElement>('calibration-import-button').addEventListener('click', () => input.click());
    input.addEventListener('change', () => {
      const file = input.files?.[0];
      input.value = '';
      if (file) void this.import(file);
    });
  }

  /** Each state from the worker: the calibration screen's coverage and progress. */
  show(st: DrawState): void {
    if (this.dialog.open) this.view.update(st);
  }

  /** The background calibration found a better fit (the client keeps it for a restart): store it. */
  found(cal: MagCalibration): void {
    this.current = cal;
    void saveCalibration(cal).then((problem) => this.board.say('calibration', problem));
  }

  private use(cal: MagCalibration | null): void {
    this.current = cal;
    this.client.setCalibration(cal);
  }

  private reset(): void {
    this.use(null);
    this.changed();
    // Said once storage has forgotten it too: an app closed at once after Reset starts afresh.
    void forgetCalibration().then((problem) =>
      this.board.say('calibration', problem ?? 'Calibration reset: turn the phone through many orientations to calibrate afresh.'),
    );
  }

  private export(): void {
    if (!this.current) {
      this.error.textContent = 'There is no calibration to export yet.';
      return;
    }
    const blob = new Blob([JSON.stringify(toStored(this.current), null, 2)], { type: 'application/json' });
    saveFile(blob, `compass-calibration-${new Date().toISOString().slice(0, 10)}.json`);
  }

  private async import(file: File): Promise<void> {
    // Refuse a large file before reading it: nothing a calibration needs is that big.
    const r =
      file.size > MAX_CALIBRATION_FILE_BYTES
        ? { calibration: null, message: `${file.name} is too large to be a calibration (${file.size} bytes).` }
        : parseImport(await file.text(), file.name);
    this.error.textContent = r.calibration ? '' : (r.message ?? '');
    if (!r.calibration) return;
    this.use(r.calibration);
    this.changed();
    this.board.say('calibration', r.message);
    this.board.say('calibration', (await saveCalibration(r.calibration)) ?? r.message);
  }
}
