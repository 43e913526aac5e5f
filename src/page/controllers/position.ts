/**
 * Position and declination: the last fix (or one typed by hand) goes to the worker for the
 * magnetic model, is kept on the phone, and is described in the settings dialog. A position typed
 * by hand stays (location fixes do not replace it) until the user asks for location again.
 */
import { ReadingKind } from '../../protocol/messages';
import type { ReadingSink } from '../../sensors/source';
import { wireSettings } from '../../ui/settings';
import type { StatusBoard } from '../status-board';
import { type StoredPosition, browserStorage, loadManualDeclination, loadPosition, saveManualDeclination, savePosition } from '../stored-settings';
import type { WorkerClient } from '../worker-client';

/** A GNSS fix is saved at most this often (a fix typed by hand at once). */
const SAVE_EVERY_MS = 60_000;
/** How long the first location fix is waited for before a north that needs it is said to be missing. */
const FIRST_FIX_WAIT_MS = 30_000;
const day = (ms: number) => new Date(ms).toISOString().slice(0, 10);

export interface PositionListener {
  (fix: GeolocationPosition): void;
}

export class PositionController {
  position: StoredPosition | null = null;
  lastFix: GeolocationPosition | null = null;
  private lastSavedMs = -Infinity;
  private readonly storage = browserStorage();
  private readonly listeners: PositionListener[] = [];
  private watchStartedMs: number | null = null;
  private locationFailed = false;
  /** The user asked for location again: the next fix replaces the position typed by hand. */
  private released = false;

  constructor(
    private readonly client: WorkerClient,
    private readonly board: StatusBoard,
    private readonly sink: ReadingSink,
  ) {
    const storedPosition = loadPosition(this.storage);
    const storedDeclination = loadManualDeclination(this.storage);
    board.say('storage', storedPosition.problem ?? storedDeclination.problem);
    if (storedPosition.value) this.use(storedPosition.value, false);
    if (storedDeclination.value !== null) client.send({ type: 'manual-declination', declinationDeg: storedDeclination.value });
    wireSettings({
      describePosition: () => ({ text: this.describe(), manual: this.position?.source === 'manual' && !this.released }),
      useLocation: () => this.useLocation(),
      setPosition: (latDeg, lonDeg) => {
        board.say('position', null);
        this.use({ latDeg, lonDeg, altKm: 0, fixMs: Date.now(), source: 'manual' }, true);
      },
      setDeclination: (declinationDeg) => {
        client.send({ type: 'manual-declination', declinationDeg });
        board.say('storage', saveManualDeclination(this.storage, declinationDeg));
      },
    });
  }

  /** Every GNSS fix, as it comes. */
  listen(fn: PositionListener): void {
    this.listeners.push(fn);
  }

  describe(): string {
    const p = this.position;
    if (!p) return this.waiting() ? 'Waiting for the first location fix…' : 'No position yet: the compass shows magnetic north until it has one.';
    const where = `${p.latDeg.toFixed(3)}°, ${p.lonDeg.toFixed(3)}°`;
    return p.source === 'gps'
      ? `Position from location services: ${where} (${day(p.fixMs)}).`
      : this.released
        ? `Position entered by hand: ${where}, until the next location fix.`
        : `Position entered by hand: ${where}. It stays until you tap “Use location services again”: location fixes do not replace it.`;
  }

  /** The first fix is still coming (location asked for, no answer yet, not long ago). */
  waiting(): boolean {
    return this.position === null && !this.locationFailed && this.watchStartedMs !== null && performance.now() - this.watchStartedMs < FIRST_FIX_WAIT_MS;
  }

  /** Leaves a position typed by hand for location services: the last fix now, if there is one, else the next. */
  private useLocation(): void {
    const p = this.position;
    if (!p || p.source !== 'manual') return;
    if (this.lastFix) this.use(fromFix(this.lastFix), true);
    else this.released = true;
  }

  watch(): void {
    if (!('geolocation' in navigator)) {
      if (!this.position) this.board.say('position', 'No location on this device: showing magnetic north. Set a position or declination with ⚙.');
      return;
    }
    this.watchStartedMs = performance.now();
    navigator.geolocation.watchPosition(
      (p) => {
        this.board.say('position', null);
        this.lastFix = p;
        this.sink(ReadingKind.Course, performance.now(), p.coords.speed ?? NaN, p.coords.heading ?? NaN, 0, 0);
        // A position typed by hand is the user's: a fix does not replace it.
        if (this.position?.source !== 'manual' || this.released) this.use(fromFix(p), true);
        for (const l of this.listeners) l(p);
      },
      (err) => {
        this.locationFailed = true;
        // Code 2 (unavailable) and 3 (timeout) are often passing; the watch stays.
        const p = this.position;
        const fallback = p
          ? `using the ${p.source === 'gps' ? `position from ${day(p.fixMs)}` : 'position entered by hand'}.`
          : 'showing magnetic north. Allow location, or set a position or declination with ⚙.';
        if (err.code === 1) this.board.say('position', `Location refused: ${fallback}`);
        else if (!p) this.board.say('position', `No location fix yet: ${fallback}`);
      },
      { enableHighAccuracy: false, maximumAge: 60_000, timeout: 30_000 },
    );
  }

  private use(p: StoredPosition, save: boolean): void {
    this.released = false;
    this.position = p;
    // The model wants today's date, whenever the fix was taken.
    this.client.send({ type: 'position', latDeg: p.latDeg, lonDeg: p.lonDeg, altKm: p.altKm, epochMs: Date.now() });
    if (save && (p.source === 'manual' || Date.now() - this.lastSavedMs > SAVE_EVERY_MS)) {
      this.lastSavedMs = Date.now();
      this.board.say('storage', savePosition(this.storage, p));
    }
  }
}

const fromFix = (p: GeolocationPosition): StoredPosition => ({
  latDeg: p.coords.latitude,
  lonDeg: p.coords.longitude,
  altKm: (p.coords.altitude ?? 0) / 1000,
  fixMs: p.timestamp,
  source: 'gps',
});
