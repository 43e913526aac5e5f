/**
 * Navigation: a destination (typed, pasted or from a link) with bearing, distance, how far to turn
 * and arrival; a bearing to follow; the unit and north numbers are shown in; the sun and the moon
 * on the dial; the sun check and its kept correction. What only these screens need (the geodesic,
 * the grid, the place reader, the QR code, the ephemeris) is loaded when first used. A link's
 * unit and north hold for that visit only, unless the user keeps them.
 */
import type { DrawState } from '../../protocol/messages';
import { buildNavLink, followNorth, parseNavLink } from '../../nav/link';
import { cleanName, parseTypedNumber } from '../../nav/typed';
import { checkAgainstSun, type SightingAxis } from '../../nav/sun-check';
import { wrap180 } from '../../core';
import { MAX_CORRECTION_DEG } from '../../nav/sun-correction';
import {
  ANGLE_UNITS,
  type AngleUnit,
  type NorthReference,
  NORTH_NAME,
  backBearingDeg,
  formatDistance,
  formatSignedDeg as signed,
  formatTurn,
  fromNorth,
  fromUnit,
  isAngleUnit,
  isNorthReference,
} from '../../nav/units';
import { type LockedBearing, type RoseView } from '../../ui/rose';
import { setFieldError } from '../../ui/field-error';
import { withName } from '../../ui/bidi';
import { byId } from '../../ui/dom';
import { type Destination, type NavPrefs, loadNavPrefs, saveNavPrefs, withRecent } from '../nav-store';
import type { StatusBoard } from '../status-board';
import { browserStorage } from '../stored-settings';
import type { PositionController } from './position';

type Lazy = typeof import('../../nav/lazy');
type Sky = typeof import('../../nav/sky');

/** Arrival: within twice the fix's stated accuracy (about 95 % where the fix states 68 %), and never under 10 m. */
const MIN_ARRIVAL_M = 10;
/** The sun moves about 0.25° a minute: its marks are refreshed this often. */
const SKY_EVERY_MS = 30_000;
/** The headings a sighting averages: the second before the tap. */
const SIGHTING_WINDOW_MS = 1000;
/** Within this of the destination's bearing the line says "ahead" rather than a turn. */
const AHEAD_DEG = 2.5;

/** "59.32930° N, 18.06860° E": a place as it was read. */
const latLon = (lat: number, lon: number) => `${Math.abs(lat).toFixed(5)}° ${lat < 0 ? 'S' : 'N'}, ${Math.abs(lon).toFixed(5)}° ${lon < 0 ? 'W' : 'E'}`;
const UNIT_WORDS: Record<AngleUnit, string> = { deg: 'degrees', 'mil-nato': 'mils', 'mil-6000': 'mils', 'mil-6300': 'streck', grad: 'gon' };
/** A unit named where the kind of mil matters: "mils (6400)". */
const unitName = (u: AngleUnit) => (u.startsWith('mil-') ? `${UNIT_WORDS[u]} (${ANGLE_UNITS[u].perTurn})` : UNIT_WORDS[u]);

const ago = (ms: number) => {
  const min = Math.round(ms / 60_000);
  return min < 1 ? 'just now' : min < 90 ? `${min} min ago` : min < 36 * 60 ? `${Math.round(min / 60)} h ago` : `${Math.round(min / 1440)} days ago`;
};

export interface NavigationHooks {
  /** Lock (or release, with null) a bearing, as the lock button does. */
  lock(b: LockedBearing | null): void;
}

export class NavigationController {
  private readonly storage = browserStorage();
  private prefs: NavPrefs;
  /** A link's unit and north, for this visit only (until the user keeps them or chooses others). */
  private visit: { unit: AngleUnit | null; north: NorthReference | null } = { unit: null, north: null };
  private lazy: Lazy | null = null;
  private lazyLoading: Promise<Lazy> | null = null;
  private sky: Sky | null = null;
  private skyMarks = { sunDeg: null as number | null, moonDeg: null as number | null, atMs: -Infinity };
  private convergence: { latDeg: number; lonDeg: number; deg: number | null } | null = null;
  private headings: Array<[number, number | null]> = [];
  private lastSighting: { offsetDeg: number; uncertaintyDeg: number } | null = null;
  /** A bearing to follow whose north is not known yet (see followBearing). */
  private pendingFollow: { deg: number; north: NorthReference } | null = null;
  private lineKey = '';
  private readonly el = {
    dialog: byId<HTMLDialogElement>('navigate'),
    form: byId<HTMLFormElement>('place-form'),
    place: byId<HTMLInputElement>('place'),
    name: byId<HTMLInputElement>('place-name'),
    error: byId<HTMLElement>('place-error'),
    decoded: byId<HTMLElement>('place-decoded'),
    now: byId<HTMLElement>('destination-now'),
    clear: byId<HTMLButtonElement>('clear-destination'),
    shareBox: byId<HTMLElement>('share-box'),
    share: byId<HTMLButtonElement>('share-link'),
    copy: byId<HTMLButtonElement>('copy-link'),
    shareNote: byId<HTMLElement>('share-note'),
    qr: byId<HTMLCanvasElement>('qr'),
    linkText: byId<HTMLElement>('link-text'),
    recentBox: byId<HTMLElement>('recent-box'),
    recent: byId<HTMLElement>('recent'),
    unit: byId<HTMLSelectElement>('unit'),
    north: byId<HTMLSelectElement>('north'),
    showSky: byId<HTMLInputElement>('show-sky'),
    linkChoice: byId<HTMLElement>('link-choice'),
    linkChoiceText: byId<HTMLElement>('link-choice-text'),
    followDialog: byId<HTMLDialogElement>('follow-dialog'),
    followForm: byId<HTMLFormElement>('follow-form'),
    follow: byId<HTMLInputElement>('follow'),
    followLabel: byId<HTMLElement>('follow-label'),
    followError: byId<HTMLElement>('follow-error'),
    line: byId<HTMLElement>('destination'),
    refused: byId<HTMLElement>('link-refused'),
    refusedText: byId<HTMLElement>('link-refused-text'),
    sunDialog: byId<HTMLDialogElement>('sun-check'),
    sunNow: byId<HTMLElement>('sun-now'),
    sunResult: byId<HTMLElement>('sun-result'),
    keep: byId<HTMLButtonElement>('keep-correction'),
    drop: byId<HTMLButtonElement>('drop-correction'),
    correctionNow: byId<HTMLElement>('correction-now'),
  };

  constructor(
    private readonly rose: RoseView,
    private readonly position: PositionController,
    private readonly board: StatusBoard,
    private readonly hooks: NavigationHooks,
  ) {
    const loaded = loadNavPrefs(this.storage);
    this.prefs = loaded.prefs;
    if (loaded.problem) board.say('settings', loaded.problem);
    this.wire();
    this.openLink(location.hash || location.search);
    window.addEventListener('hashchange', () => this.openLink(location.hash));
    if (this.prefs.destination || this.north() === 'grid') void this.loadLazy();
    if (this.prefs.showSky) void this.loadSky();
    position.listen(() => this.refresh());
    this.applyView();
  }

  private unit(): AngleUnit {
    return this.visit.unit ?? this.prefs.unit;
  }
  private north(): NorthReference {
    return this.visit.north ?? this.prefs.north;
  }

  /** Each state from the worker. */
  show(st: DrawState): void {
    this.headings.push([performance.now(), st.headingDeg]);
    while (this.headings.length > 0 && this.headings[0][0] < performance.now() - SIGHTING_WINDOW_MS) this.headings.shift();
    this.refresh();
  }

  /** The calibration changed (a new fit, a reset, an import): a sun correction made with the old one no longer holds. */
  calibrationChanged(): void {
    if (!this.prefs.correction) return;
    this.prefs.correction = null;
    this.save();
    this.applyView();
    this.board.say('app', 'The sun correction was dropped: the calibration changed. Check against the sun again if you need it.');
  }

  private save(): void {
    this.board.say('storage', saveNavPrefs(this.storage, this.prefs));
  }

  private loadLazy(): Promise<Lazy> {
    this.lazyLoading ??= import('../../nav/lazy').then(
      (m) => {
        this.lazy = m;
        this.refresh();
        return m;
      },
      (e) => {
        this.lazyLoading = null;
        this.board.say('app', 'Part of the app could not be loaded (offline before it was stored?): reload once online.');
        throw e;
      },
    );
    return this.lazyLoading;
  }

  private async loadSky(): Promise<Sky | null> {
    if (this.sky) return this.sky;
    try {
      this.sky = await import('../../nav/sky');
    } catch {
      this.board.say('app', 'The sun and moon positions could not be loaded: reload once online.');
      return null;
    }
    this.skyMarks.atMs = -Infinity;
    this.refresh();
    return this.sky;
  }

  private here(): { latDeg: number; lonDeg: number } | null {
    const p = this.position.position;
    return p ? { latDeg: p.latDeg, lonDeg: p.lonDeg } : null;
  }

  private convergenceDeg(): number | null {
    const h = this.here();
    if (!h || !this.lazy) return null;
    const c = this.convergence;
    if (!c || Math.abs(c.latDeg - h.latDeg) > 0.01 || Math.abs(c.lonDeg - h.lonDeg) > 0.01) {
      this.convergence = { ...h, deg: this.lazy.gridConvergenceDeg(h.latDeg, h.lonDeg) };
    }
    return this.convergence!.deg;
  }

  private applyView(): void {
    const c = this.prefs.correction;
    this.rose.setView({
      unit: this.unit(),
      north: this.north(),
      convergenceDeg: this.convergenceDeg(),
      correctionDeg: c?.offsetDeg ?? 0,
      correctionNote: c ? `sun-corrected ${signed(c.offsetDeg)} ±${c.uncertaintyDeg.toFixed(1)}° (${ago(Date.now() - c.takenMs)})` : null,
      positionPending: this.position.waiting(),
    });
  }

  /** A true bearing as the user reads it now: "123° T", "2187 mil G". */
  private fmt(trueDeg: number): string {
    return this.rose.formatted({ deg: trueDeg, north: 'true' });
  }

  /** The destination line, rebuilt only when its words change; its kind (turn left, ahead, arrived) announced when that changes. */
  private setLine(key: string, name: string, before: string, after: string): void {
    const line = this.el.line;
    const text = `${before}${name}${after}`;
    if (line.textContent !== text) line.replaceChildren(...withName(before, name, after));
    if (key !== this.lineKey) {
      this.lineKey = key;
      this.rose.announcer.setLine('destination', key === 'waiting' ? '' : key, text);
    }
  }

  private refresh(): void {
    if (this.pendingFollow) this.followBearing(this.pendingFollow.deg, this.pendingFollow.north);
    this.applyView();
    const here = this.here(),
      d = this.prefs.destination;
    let destinationDeg: number | null = null;
    const name = d?.name ?? 'the destination';
    if (!d) {
      this.el.line.hidden = true;
      if (this.lineKey !== '') {
        this.lineKey = '';
        this.rose.announcer.setLine('destination', '', '');
      }
    } else if (!here) {
      this.el.line.hidden = false;
      this.setLine('waiting', name, 'To ', ': waiting for your position…');
    } else if (this.lazy) {
      const leg = this.lazy.geodesicLeg(here.latDeg, here.lonDeg, d.latDeg, d.lonDeg);
      destinationDeg = leg.initialBearingDeg;
      const fix = this.position.lastFix;
      const radiusM = fix && this.position.position?.source === 'gps' ? Math.max(MIN_ARRIVAL_M, 2 * fix.coords.accuracy) : null;
      const arrived = radiusM !== null && leg.distanceM <= radiusM;
      const line = this.el.line;
      line.hidden = false;
      line.dataset.arrived = String(arrived);
      line.dataset.distanceM = leg.distanceM.toFixed(1);
      line.dataset.bearingDeg = leg.initialBearingDeg.toFixed(2);
      if (arrived) {
        this.setLine('arrived', name, 'Arrived at ', ` (within ${Math.round(radiusM!)} m)`);
      } else {
        const shown = this.rose.shown();
        const st = this.rose.state();
        let turn = '',
          key = 'no-heading';
        if (shown && st) {
          const nowTrue = shown.north === 'true' ? shown.deg : st.declinationDeg === null ? null : shown.deg + st.declinationDeg;
          if (nowTrue !== null) {
            const off = wrap180(leg.initialBearingDeg - nowTrue);
            line.dataset.turnDeg = off.toFixed(2);
            key = Math.abs(off) < AHEAD_DEG ? 'ahead' : off > 0 ? 'right' : 'left';
            turn = key === 'ahead' ? ' · ahead' : ` · turn ${formatTurn(off, this.unit())} ${key}`;
          }
        }
        const from = this.position.position?.source === 'manual' ? ' (from the position entered by hand)' : '';
        this.setLine(
          key,
          name,
          'To ',
          `: ${formatDistance(leg.distanceM)} at ${this.fmt(leg.initialBearingDeg)}${turn} · back ${this.fmt(backBearingDeg(leg.initialBearingDeg))}${from}`,
        );
      }
    }
    // The sky, refreshed every half minute while shown.
    if (this.prefs.showSky && this.sky && here && performance.now() - this.skyMarks.atMs > SKY_EVERY_MS) {
      const s = this.sky.skyAt(Date.now(), here.latDeg, here.lonDeg);
      this.skyMarks = {
        sunDeg: s.sun.altitudeDeg > 0 ? s.sun.azimuthDeg : null,
        moonDeg: s.moon.altitudeDeg > 0 ? s.moon.azimuthDeg : null,
        atMs: performance.now(),
      };
    }
    const sky = this.prefs.showSky ? this.skyMarks : { sunDeg: null, moonDeg: null };
    this.rose.setMarks({ destinationDeg, sunDeg: sky.sunDeg, moonDeg: sky.moonDeg });
  }

  private setDestination(d: Destination | null): void {
    this.prefs.destination = d;
    if (d) this.prefs.recent = withRecent(this.prefs.recent, d);
    this.save();
    if (d) void this.loadLazy();
    this.showRefused(null);
    void this.renderDialog();
    this.refresh();
  }

  /** A refused link is said where the destination would be, until the user has read it. */
  private showRefused(message: string | null): void {
    this.el.refused.hidden = message === null;
    this.el.refusedText.textContent = message ?? '';
    if (message) this.rose.announcer.setLine('link', message, message);
  }

  /** A link's destination and bearing; a bad link changes nothing and says why. */
  private openLink(text: string): void {
    const r = parseNavLink(text);
    if (!r.ok) {
      this.showRefused(r.message);
      return;
    }
    if (!r.link) return;
    const l = r.link;
    // The link's unit and north for this visit; the saved choice stays for the next.
    this.visit = { unit: l.unit, north: l.north };
    this.syncSelects();
    if (l.north === 'grid') void this.loadLazy();
    if (l.to) this.setDestination({ latDeg: l.to.latDeg, lonDeg: l.to.lonDeg, name: l.name });
    else this.showRefused(null);
    if (l.followDeg !== null) this.followBearing(l.followDeg, followNorth(l));
    this.applyView();
  }

  /** The settings' selects show what is in use, and say when it is the link's, for this visit. */
  private syncSelects(): void {
    const el = this.el;
    el.unit.value = this.unit();
    el.north.value = this.north();
    const from = [this.visit.north && NORTH_NAME[this.visit.north], this.visit.unit && unitName(this.visit.unit)].filter(Boolean);
    const differs = (this.visit.north !== null && this.visit.north !== this.prefs.north) || (this.visit.unit !== null && this.visit.unit !== this.prefs.unit);
    el.linkChoice.hidden = !differs;
    el.linkChoiceText.textContent = differs
      ? `${from.join(' and ').replace(/^./, (c) => c.toUpperCase())}: from the link you opened, for this visit only.`
      : '';
  }

  /**
   * Locks a bearing read in `north`. A north not known yet (no declination or grid before the
   * position, or before the grid's chunk) keeps the bearing pending: each refresh tries again.
   */
  private followBearing(deg: number, north: NorthReference): boolean {
    const st = this.rose.state();
    const t = fromNorth(deg, north, st?.declinationDeg ?? null, this.convergenceDeg());
    if (t === null) {
      if (!this.pendingFollow)
        this.board.say(
          'app',
          `A bearing from ${NORTH_NAME[north]} needs ${north === 'grid' ? 'a position inside UTM' : 'the declination, from a position'}: it is followed once there is one.`,
        );
      this.pendingFollow = { deg, north };
      if (north === 'grid') void this.loadLazy();
      return false;
    }
    if (this.pendingFollow) {
      this.pendingFollow = null;
      this.board.say('app', null);
    }
    this.hooks.lock({ deg: t, north: 'true' });
    return true;
  }

  private sharedLink(): string | null {
    const d = this.prefs.destination;
    if (!d) return null;
    const lock = this.rose.lockedBearing();
    const base = location.href.split('#')[0].split('?')[0];
    return buildNavLink(base, {
      to: { latDeg: d.latDeg, lonDeg: d.lonDeg },
      name: d.name,
      followDeg: lock?.north === 'true' ? lock.deg : null,
      north: lock ? 'true' : null,
      unit: null,
    });
  }

  private async renderDialog(): Promise<void> {
    const d = this.prefs.destination;
    this.el.clear.hidden = !d;
    this.el.shareBox.hidden = !d;
    this.el.now.replaceChildren(
      ...(d ? withName('Destination: ', d.name ?? 'unnamed', ` · ${latLon(d.latDeg, d.lonDeg)}`) : [document.createTextNode('No destination.')]),
    );
    this.el.recentBox.hidden = this.prefs.recent.length === 0;
    this.el.recent.replaceChildren(
      ...this.prefs.recent.map((r) => {
        const b = document.createElement('button');
        b.type = 'button';
        b.className = 'secondary';
        b.append(...withName('', r.name ?? 'Unnamed', ` · ${r.latDeg.toFixed(4)}, ${r.lonDeg.toFixed(4)}`));
        b.addEventListener('click', () => {
          this.setDestination(r);
          this.el.dialog.close();
        });
        return b;
      }),
    );
    this.el.share.hidden = !('share' in navigator);
    const link = this.sharedLink();
    if (link) {
      this.el.linkText.textContent = link;
      const lazy = await this.loadLazy();
      // One canvas pixel per module, four modules of quiet zone; CSS draws it large enough to scan.
      lazy.qrCode(link).toCanvas(this.el.qr, { pad: 4, on: [0, 0, 0, 255], off: [255, 255, 255, 255] });
    }
  }

  /** What the place box holds, read: shown under it as it is typed, so what is used is seen first. */
  private decodePlace(): ReturnType<Lazy['parsePlace']> | null {
    const el = this.el;
    if (!this.lazy || el.place.value.trim() === '') {
      el.decoded.textContent = '';
      return null;
    }
    const r = this.lazy.parsePlace(el.place.value);
    if (!r.ok) {
      el.decoded.textContent = '';
      return r;
    }
    const here = this.here();
    const far = here ? ` · ${formatDistance(this.lazy.geodesicLeg(here.latDeg, here.lonDeg, r.place.latDeg, r.place.lonDeg).distanceM)}` : '';
    const name = el.name.value.trim() || r.place.name;
    const read = `${latLon(r.place.latDeg, r.place.lonDeg)}${far}`,
      how = ` (${r.place.how})`;
    el.decoded.replaceChildren(...(name ? withName(`${read} · `, name, how) : [document.createTextNode(read + how)]));
    return r;
  }

  private wire(): void {
    const el = this.el;
    this.syncSelects();
    el.showSky.checked = this.prefs.showSky;
    byId<HTMLButtonElement>('open-navigate').addEventListener('click', () => {
      setFieldError(el.place, el.error, null);
      el.shareNote.textContent = '';
      void this.renderDialog();
      el.dialog.showModal();
      void this.loadLazy().then(() => this.decodePlace());
    });
    el.place.addEventListener('input', () => {
      setFieldError(el.place, el.error, null);
      this.decodePlace();
    });
    el.name.addEventListener('input', () => this.decodePlace());
    // Enter in either box (the keyboard's Go) is "Go there".
    el.form.addEventListener('submit', async (e) => {
      e.preventDefault();
      await this.loadLazy();
      const r = this.decodePlace() ?? { ok: false as const, message: `Enter a place: ${this.lazy!.PLACE_FORMATS}.` };
      if (!r.ok) {
        setFieldError(el.place, el.error, r.message);
        el.place.focus();
        return;
      }
      setFieldError(el.place, el.error, null);
      const name = cleanName(el.name.value) ?? r.place.name;
      this.setDestination({ latDeg: r.place.latDeg, lonDeg: r.place.lonDeg, name });
      el.place.value = '';
      el.name.value = '';
      el.decoded.textContent = '';
      el.dialog.close();
    });
    el.clear.addEventListener('click', () => this.setDestination(null));
    el.share.addEventListener('click', async () => {
      const url = this.sharedLink();
      if (!url) return;
      try {
        await navigator.share({ url, title: this.prefs.destination?.name ?? 'A destination for the compass' });
      } catch (e) {
        if ((e as Error).name !== 'AbortError') el.shareNote.textContent = 'Sharing failed; copy the link instead.';
      }
    });
    el.copy.addEventListener('click', async () => {
      const url = this.sharedLink();
      if (!url) return;
      try {
        await navigator.clipboard.writeText(url);
        el.shareNote.textContent = 'Link copied.';
      } catch {
        el.shareNote.textContent = 'Copying is not allowed here: select the link below and copy it.';
      }
    });
    byId<HTMLButtonElement>('link-refused-ok').addEventListener('click', () => this.showRefused(null));
    el.unit.addEventListener('change', () => {
      if (!isAngleUnit(el.unit.value)) return;
      this.prefs.unit = el.unit.value;
      this.visit.unit = null;
      this.chosen();
    });
    el.north.addEventListener('change', () => {
      if (!isNorthReference(el.north.value)) return;
      this.prefs.north = el.north.value;
      this.visit.north = null;
      if (this.prefs.north === 'grid') void this.loadLazy();
      this.chosen();
    });
    byId<HTMLButtonElement>('keep-link-choice').addEventListener('click', () => {
      this.prefs.unit = this.unit();
      this.prefs.north = this.north();
      this.visit = { unit: null, north: null };
      this.chosen();
    });
    el.showSky.addEventListener('change', () => {
      this.prefs.showSky = el.showSky.checked;
      this.save();
      if (this.prefs.showSky) void this.loadSky();
      else this.refresh();
    });
    byId<HTMLButtonElement>('open-follow').addEventListener('click', () => {
      const turn = ANGLE_UNITS[this.unit()].perTurn;
      el.followLabel.textContent = `Bearing in ${unitName(this.unit())} from ${NORTH_NAME[this.north()]} (0 to ${turn})`;
      el.follow.placeholder = this.unit() === 'deg' ? '245' : String(Math.round((245 * turn) / 360));
      setFieldError(el.follow, el.followError, null);
      el.followDialog.showModal();
    });
    el.follow.addEventListener('input', () => setFieldError(el.follow, el.followError, null));
    // Enter (the keyboard's Go) is "Follow it".
    el.followForm.addEventListener('submit', (e) => {
      e.preventDefault();
      const turn = ANGLE_UNITS[this.unit()].perTurn;
      const v = parseTypedNumber(el.follow.value, 0, turn);
      if (v === null) {
        setFieldError(el.follow, el.followError, `A bearing is a number from 0 to ${turn} ${UNIT_WORDS[this.unit()]} (${turn} is north, as 0 is).`);
        el.follow.focus();
        return;
      }
      if (this.followBearing(fromUnit(v, this.unit()), this.north())) {
        el.follow.value = '';
        el.followDialog.close();
      } else
        setFieldError(
          el.follow,
          el.followError,
          `A bearing from ${NORTH_NAME[this.north()]} needs ${this.north() === 'grid' ? 'a position inside UTM' : 'the declination, from a position'}: it is followed once there is one.`,
        );
    });
    byId<HTMLButtonElement>('open-sun-check').addEventListener('click', () => {
      el.dialog.close();
      void this.openSunCheck();
    });
    byId<HTMLButtonElement>('sight').addEventListener('click', () => void this.sight());
    byId<HTMLButtonElement>('use-camera').addEventListener('click', () => void this.startCamera());
    el.sunDialog.addEventListener('close', () => this.stopCamera());
    el.keep.addEventListener('click', () => {
      if (!this.lastSighting) return;
      this.prefs.correction = { ...this.lastSighting, takenMs: Date.now() };
      this.save();
      this.applyView();
      this.renderCorrection();
    });
    el.drop.addEventListener('click', () => {
      this.prefs.correction = null;
      this.save();
      this.applyView();
      this.renderCorrection();
    });
  }

  /** The user chose a unit or a north (or kept the link's): saved for later visits. */
  private chosen(): void {
    this.save();
    this.syncSelects();
    this.refresh();
  }

  private camera: MediaStream | null = null;

  /** The back camera behind a crosshair, for aiming at the sun upright. Asked for only from this tap. */
  private async startCamera(): Promise<void> {
    const el = this.el;
    if (!navigator.mediaDevices?.getUserMedia) {
      el.sunResult.textContent = 'This browser gives no camera to a page: aim by the top edge instead.';
      return;
    }
    try {
      this.camera = await navigator.mediaDevices.getUserMedia({ video: { facingMode: 'environment' }, audio: false });
    } catch (e) {
      const name = (e as Error).name;
      el.sunResult.textContent =
        name === 'NotAllowedError'
          ? 'The camera is not allowed: aim by the top edge, or allow the camera in the site settings.'
          : 'No camera could be opened: aim by the top edge instead.';
      return;
    }
    const video = byId<HTMLVideoElement>('sight-video');
    video.srcObject = this.camera;
    byId<HTMLElement>('sight-view').hidden = false;
    byId<HTMLButtonElement>('use-camera').hidden = true;
    el.sunResult.textContent = 'Hold the phone upright and put the sun on the crosshair (do not look at the sun itself), then tap Sight.';
  }

  private stopCamera(): void {
    for (const t of this.camera?.getTracks() ?? []) t.stop();
    this.camera = null;
    byId<HTMLVideoElement>('sight-video').srcObject = null;
    byId<HTMLElement>('sight-view').hidden = true;
    byId<HTMLButtonElement>('use-camera').hidden = false;
  }

  private renderCorrection(): void {
    const c = this.prefs.correction;
    this.el.drop.hidden = !c;
    this.el.correctionNow.textContent = c
      ? `Kept: every heading is corrected by ${signed(c.offsetDeg)} ±${c.uncertaintyDeg.toFixed(1)}°, measured ${ago(Date.now() - c.takenMs)}; it is dropped when the calibration changes.`
      : "No correction is applied: the headings are the compass's own.";
  }

  private async openSunCheck(): Promise<void> {
    const el = this.el;
    el.sunResult.textContent = '';
    el.keep.hidden = true;
    this.renderCorrection();
    el.sunDialog.showModal();
    const sky = await this.loadSky();
    const here = this.here();
    if (!sky) return;
    if (!here) {
      el.sunNow.textContent = 'The sun check needs your position (location, or one set with ⚙).';
      return;
    }
    const s = sky.skyAt(Date.now(), here.latDeg, here.lonDeg).sun;
    el.sunNow.textContent =
      s.altitudeDeg > 0
        ? `The sun is at ${this.fmt(s.azimuthDeg)}, ${Math.round(s.altitudeDeg)}° above the horizon.`
        : 'The sun is below the horizon here now.';
  }

  private async sight(): Promise<void> {
    const el = this.el;
    const sky = await this.loadSky();
    const here = this.here(),
      st = this.rose.state();
    if (!sky || !here || !st) {
      el.sunResult.textContent = 'The sun check needs your position and a heading.';
      return;
    }
    if (st.headingDeg === null) {
      el.sunResult.textContent = 'The compass shows no true heading now: it needs a heading and a position.';
      return;
    }
    const axis: SightingAxis = st.axis === 'camera' ? 'camera' : 'top-edge';
    const sun = sky.skyAt(Date.now(), here.latDeg, here.lonDeg).sun;
    const r = checkAgainstSun({ sun, axis, headingsDeg: this.headings.map((h) => h[1]) });
    el.sunResult.dataset.offset = r.ok ? r.offsetDeg.toFixed(2) : '';
    el.sunResult.dataset.uncertainty = r.ok ? r.uncertaintyDeg.toFixed(2) : '';
    if (!r.ok) {
      el.sunResult.textContent = r.message;
      el.keep.hidden = true;
      return;
    }
    this.lastSighting = { offsetDeg: r.offsetDeg, uncertaintyDeg: r.uncertaintyDeg };
    const off = -r.offsetDeg;
    const within = Math.abs(off) <= r.uncertaintyDeg;
    el.sunResult.textContent = `The compass reads ${Math.abs(off).toFixed(1)}° ${off > 0 ? 'east' : 'west'} of the sun ± ${r.uncertaintyDeg.toFixed(1)}° (${axis === 'camera' ? 'through the camera' : 'by the top edge'})${within ? ": within the sighting's uncertainty, so no correction is needed." : '.'}`;
    // Beyond what a correction may be (nav/sun-correction.ts), the compass needs calibrating: nothing to keep.
    el.keep.hidden = Math.abs(r.offsetDeg) > MAX_CORRECTION_DEG || !(r.uncertaintyDeg > 0);
    if (el.keep.hidden) el.sunResult.textContent += ` That is more than a correction should cover (±${MAX_CORRECTION_DEG}°): calibrate the compass.`;
  }
}
