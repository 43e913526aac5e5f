/**
 * Navigation: a destination (typed, pasted or from a link) with bearing, distance, how far to turn
 * and arrival; a bearing to follow; the unit and north numbers are shown in; the sun and the moon
 * on the dial; the sun check and its kept correction. What only these screens need (the geodesic,
 * the grid, the place reader, the QR code, the ephemeris) is loaded when first used.
 */
import type { DrawState } from '../../protocol/messages';
import { buildNavLink, parseNavLink } from '../../nav/link';
import { checkAgainstSun, type SightingAxis } from '../../nav/sun-check';
import { wrap180 } from '../../core/angles';
import { ANGLE_UNITS, type NorthReference, NORTH_NAME, backBearingDeg, formatDistance, formatSignedDeg as signed, formatTurn, fromNorth, fromUnit, isAngleUnit, isNorthReference } from '../../nav/units';
import { type LockedBearing, type RoseView, buildLabels } from '../../ui/rose';
import { byId } from '../dom';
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
  private lazy: Lazy | null = null;
  private lazyLoading: Promise<Lazy> | null = null;
  private sky: Sky | null = null;
  private skyMarks = { sunDeg: null as number | null, moonDeg: null as number | null, atMs: -Infinity };
  private convergence: { latDeg: number; lonDeg: number; deg: number | null } | null = null;
  private headings: Array<[number, number | null]> = [];
  private lastSighting: { offsetDeg: number; uncertaintyDeg: number } | null = null;
  /** A bearing to follow whose north is not known yet (see followBearing). */
  private pendingFollow: { deg: number; north: NorthReference } | null = null;
  private readonly el = {
    dialog: byId<HTMLDialogElement>('navigate'), place: byId<HTMLInputElement>('place'), name: byId<HTMLInputElement>('place-name'),
    error: byId<HTMLElement>('place-error'), now: byId<HTMLElement>('destination-now'), clear: byId<HTMLButtonElement>('clear-destination'),
    shareBox: byId<HTMLElement>('share-box'), share: byId<HTMLButtonElement>('share-link'), copy: byId<HTMLButtonElement>('copy-link'),
    qr: byId<HTMLCanvasElement>('qr'), linkText: byId<HTMLElement>('link-text'), recentBox: byId<HTMLElement>('recent-box'), recent: byId<HTMLElement>('recent'),
    unit: byId<HTMLSelectElement>('unit'), north: byId<HTMLSelectElement>('north'), showSky: byId<HTMLInputElement>('show-sky'),
    follow: byId<HTMLInputElement>('follow'), line: byId<HTMLElement>('destination'), labels: byId<SVGGElement>('labels'),
    sunDialog: byId<HTMLDialogElement>('sun-check'), sunNow: byId<HTMLElement>('sun-now'), sunResult: byId<HTMLElement>('sun-result'),
    keep: byId<HTMLButtonElement>('keep-correction'), drop: byId<HTMLButtonElement>('drop-correction'), correctionNow: byId<HTMLElement>('correction-now'),
  };

  constructor(private readonly rose: RoseView, private readonly position: PositionController, private readonly board: StatusBoard, private readonly hooks: NavigationHooks) {
    const loaded = loadNavPrefs(this.storage);
    this.prefs = loaded.prefs;
    if (loaded.problem) board.say('storage', loaded.problem);
    this.wire();
    this.applyView();
    buildLabels(this.el.labels, this.prefs.unit);
    this.openLink(location.hash || location.search);
    window.addEventListener('hashchange', () => this.openLink(location.hash));
    if (this.prefs.destination || this.prefs.north === 'grid') void this.loadLazy();
    if (this.prefs.showSky) void this.loadSky();
    position.listen(() => this.refresh());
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

  private save(): void { this.board.say('storage', saveNavPrefs(this.storage, this.prefs)); }

  private loadLazy(): Promise<Lazy> {
    this.lazyLoading ??= import('../../nav/lazy').then((m) => { this.lazy = m; this.refresh(); return m; }, (e) => {
      this.lazyLoading = null;
      this.board.say('app', 'Part of the app could not be loaded (offline before it was stored?): reload once online.');
      throw e;
    });
    return this.lazyLoading;
  }

  private async loadSky(): Promise<Sky | null> {
    if (this.sky) return this.sky;
    try { this.sky = await import('../../nav/sky'); } catch { this.board.say('app', 'The sun and moon positions could not be loaded: reload once online.'); return null; }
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
      unit: this.prefs.unit, north: this.prefs.north, convergenceDeg: this.convergenceDeg(),
      correctionDeg: c?.offsetDeg ?? 0,
      correctionNote: c ? `sun-corrected ${signed(c.offsetDeg)} ±${c.uncertaintyDeg.toFixed(1)}° (${ago(Date.now() - c.takenMs)})` : null,
    });
  }

  /** A true bearing as the user reads it now: "123° T", "2187 mil G". */
  private fmt(trueDeg: number): string { return this.rose.formatted({ deg: trueDeg, north: 'true' }); }

  private refresh(): void {
    if (this.pendingFollow) this.followBearing(this.pendingFollow.deg, this.pendingFollow.north);
    this.applyView();
    const here = this.here(), d = this.prefs.destination;
    let destinationDeg: number | null = null;
    if (!d) { this.el.line.hidden = true; } else if (!here) {
      this.el.line.hidden = false;
      this.el.line.textContent = `To ${d.name ?? 'the destination'}: waiting for your position…`;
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
      const name = d.name ?? 'the destination';
      if (arrived) {
        line.textContent = `Arrived at ${name} (within ${Math.round(radiusM!)} m)`;
      } else {
        const shown = this.rose.shown();
        const st = this.rose.state();
        let turn = '';
        if (shown && st) {
          const nowTrue = shown.north === 'true' ? shown.deg : st.declinationDeg === null ? null : shown.deg + st.declinationDeg;
          if (nowTrue !== null) {
            const off = wrap180(leg.initialBearingDeg - nowTrue);
            line.dataset.turnDeg = off.toFixed(2);
            turn = Math.abs(off) < 2.5 ? ' · ahead' : ` · turn ${formatTurn(off, this.prefs.unit)} ${off > 0 ? 'right' : 'left'}`;
          }
        }
        const from = this.position.position?.source === 'manual' ? ' (from the position entered by hand)' : '';
        line.textContent = `To ${name}: ${formatDistance(leg.distanceM)} at ${this.fmt(leg.initialBearingDeg)}${turn} · back ${this.fmt(backBearingDeg(leg.initialBearingDeg))}${from}`;
      }
    }
    // The sky, refreshed every half minute while shown.
    if (this.prefs.showSky && this.sky && here && performance.now() - this.skyMarks.atMs > SKY_EVERY_MS) {
      const s = this.sky.skyAt(Date.now(), here.latDeg, here.lonDeg);
      this.skyMarks = { sunDeg: s.sun.altitudeDeg > 0 ? s.sun.azimuthDeg : null, moonDeg: s.moon.altitudeDeg > 0 ? s.moon.azimuthDeg : null, atMs: performance.now() };
    }
    const sky = this.prefs.showSky ? this.skyMarks : { sunDeg: null, moonDeg: null };
    this.rose.setMarks({ destinationDeg, sunDeg: sky.sunDeg, moonDeg: sky.moonDeg });
  }

  private setDestination(d: Destination | null): void {
    this.prefs.destination = d;
    if (d) this.prefs.recent = withRecent(this.prefs.recent, d);
    this.save();
    if (d) void this.loadLazy();
    void this.renderDialog();
    this.refresh();
  }

  /** A link's destination and bearing; a bad link changes nothing and says why. */
  private openLink(text: string): void {
    const r = parseNavLink(text);
    if (!r.ok) { this.board.say('app', r.message); return; }
    if (!r.link) return;
    const l = r.link;
    if (l.north) { this.prefs.north = l.north; this.el.north.value = l.north; }
    if (l.to) this.setDestination({ latDeg: l.to.latDeg, lonDeg: l.to.lonDeg, name: l.name });
    if (l.followDeg !== null) this.followBearing(l.followDeg, l.north ?? 'true');
    this.board.say('app', null);
  }

  /**
   * Locks a bearing read in `north`. A north not known yet (no declination or grid before the
   * position, or before the grid's chunk) keeps the bearing pending: each refresh tries again.
   */
  private followBearing(deg: number, north: NorthReference): boolean {
    const st = this.rose.state();
    const t = fromNorth(deg, north, st?.declinationDeg ?? null, this.convergenceDeg());
    if (t === null) {
      if (!this.pendingFollow) this.board.say('app', `A bearing from ${NORTH_NAME[north]} needs ${north === 'grid' ? 'a position inside UTM' : 'the declination, from a position'}: it is followed once there is one.`);
      this.pendingFollow = { deg, north };
      if (north === 'grid') void this.loadLazy();
      return false;
    }
    if (this.pendingFollow) { this.pendingFollow = null; this.board.say('app', null); }
    this.hooks.lock({ deg: t, north: 'true' });
    return true;
  }


  private sharedLink(): string | null {
    const d = this.prefs.destination;
    if (!d) return null;
    const lock = this.rose.lockedBearing();
    const base = location.href.split('#')[0].split('?')[0];
    return buildNavLink(base, { to: { latDeg: d.latDeg, lonDeg: d.lonDeg }, name: d.name, followDeg: lock?.north === 'true' ? lock.deg : null, north: lock ? 'true' : null, unit: null });
  }

  private async renderDialog(): Promise<void> {
    const d = this.prefs.destination;
    this.el.clear.hidden = !d;
    this.el.shareBox.hidden = !d;
    this.el.now.textContent = d ? `Destination: ${d.name ? `${d.name}, ` : ''}${d.latDeg.toFixed(5)}°, ${d.lonDeg.toFixed(5)}°` : 'No destination.';
    this.el.recentBox.hidden = this.prefs.recent.length === 0;
    this.el.recent.replaceChildren(...this.prefs.recent.map((r) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.className = 'secondary';
      b.textContent = `${r.name ?? 'Unnamed'} · ${r.latDeg.toFixed(4)}, ${r.lonDeg.toFixed(4)}`;
      b.addEventListener('click', () => { this.setDestination(r); this.el.dialog.close(); });
      return b;
    }));
    this.el.share.hidden = !('share' in navigator);
    const link = this.sharedLink();
    if (link) {
      this.el.linkText.textContent = link;
      const lazy = await this.loadLazy();
      lazy.qrCode(link).toCanvas(this.el.qr);
    }
  }

  private wire(): void {
    const el = this.el;
    el.unit.value = this.prefs.unit;
    el.north.value = this.prefs.north;
    el.showSky.checked = this.prefs.showSky;
    byId<HTMLButtonElement>('open-navigate').addEventListener('click', () => {
      el.error.textContent = '';
      void this.renderDialog();
      el.dialog.showModal();
      void this.loadLazy();
    });
    byId<HTMLButtonElement>('go').addEventListener('click', async () => {
      const lazy = await this.loadLazy();
      const r = lazy.parsePlace(el.place.value);
      if (!r.ok) { el.error.textContent = r.message; return; }
      el.error.textContent = '';
      const name = el.name.value.trim() || r.place.name;
      this.setDestination({ latDeg: r.place.latDeg, lonDeg: r.place.lonDeg, name: name ? name.slice(0, 80) : null });
      el.place.value = '';
      el.name.value = '';
      el.dialog.close();
    });
    el.clear.addEventListener('click', () => this.setDestination(null));
    el.share.addEventListener('click', async () => {
      const url = this.sharedLink();
      if (!url) return;
      try { await navigator.share({ url, title: this.prefs.destination?.name ?? 'A destination for the compass' }); } catch (e) {
        if ((e as Error).name !== 'AbortError') el.error.textContent = 'Sharing failed; copy the link instead.';
      }
    });
    el.copy.addEventListener('click', async () => {
      const url = this.sharedLink();
      if (!url) return;
      try { await navigator.clipboard.writeText(url); el.error.textContent = 'Link copied.'; } catch { el.error.textContent = 'Copying is not allowed here: select the link below and copy it.'; }
    });
    el.unit.addEventListener('change', () => {
      if (!isAngleUnit(el.unit.value)) return;
      this.prefs.unit = el.unit.value;
      buildLabels(el.labels, this.prefs.unit);
      this.save();
      this.refresh();
    });
    el.north.addEventListener('change', () => {
      if (!isNorthReference(el.north.value)) return;
      this.prefs.north = el.north.value;
      this.save();
      if (this.prefs.north === 'grid') void this.loadLazy();
      this.refresh();
    });
    el.showSky.addEventListener('change', () => {
      this.prefs.showSky = el.showSky.checked;
      this.save();
      if (this.prefs.showSky) void this.loadSky(); else this.refresh();
    });
    byId<HTMLButtonElement>('follow-go').addEventListener('click', () => {
      const v = Number(el.follow.value.trim().replace(',', '.'));
      const turn = ANGLE_UNITS[this.prefs.unit].perTurn;
      if (el.follow.value.trim() === '' || !Number.isFinite(v) || v < 0 || v >= turn) {
        el.error.textContent = `A bearing is a number from 0 to ${turn} in ${this.prefs.unit === 'deg' ? 'degrees' : 'the unit chosen below'}.`;
        return;
      }
      if (this.followBearing(fromUnit(v, this.prefs.unit), this.prefs.north)) el.dialog.close();
    });
    byId<HTMLButtonElement>('open-sun-check').addEventListener('click', () => { el.dialog.close(); void this.openSunCheck(); });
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

  private camera: MediaStream | null = null;

  /** The back camera behind a crosshair, for aiming at the sun upright. Asked for only from this tap. */
  private async startCamera(): Promise<void> {
    const el = this.el;
    if (!navigator.mediaDevices?.getUserMedia) { el.sunResult.textContent = 'This browser gives no camera to a page: aim by the top edge instead.'; return; }
    try {
      this.camera = await navigator.mediaDevices.getUserMedia({ video: { facingMode: 'environment' }, audio: false });
    } catch (e) {
      const name = (e as Error).name;
      el.sunResult.textContent = name === 'NotAllowedError'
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
      : 'No correction is applied: the headings are the compass\'s own.';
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
    if (!here) { el.sunNow.textContent = 'The sun check needs your position (location, or one set with ⚙).'; return; }
    const s = sky.skyAt(Date.now(), here.latDeg, here.lonDeg).sun;
    el.sunNow.textContent = s.altitudeDeg > 0
      ? `The sun is at ${this.fmt(s.azimuthDeg)}, ${Math.round(s.altitudeDeg)}° above the horizon.`
      : 'The sun is below the horizon here now.';
  }

  private async sight(): Promise<void> {
    const el = this.el;
    const sky = await this.loadSky();
    const here = this.here(), st = this.rose.state();
    if (!sky || !here || !st) { el.sunResult.textContent = 'The sun check needs your position and a heading.'; return; }
    if (st.headingDeg === null) { el.sunResult.textContent = 'The compass shows no true heading now: it needs a heading and a position.'; return; }
    const axis: SightingAxis = st.axis === 'camera' ? 'camera' : 'top-edge';
    const sun = sky.skyAt(Date.now(), here.latDeg, here.lonDeg).sun;
    const r = checkAgainstSun({ sun, axis, headingsDeg: this.headings.map((h) => h[1]) });
    el.sunResult.dataset.offset = r.ok ? r.offsetDeg.toFixed(2) : '';
    el.sunResult.dataset.uncertainty = r.ok ? r.uncertaintyDeg.toFixed(2) : '';
    if (!r.ok) { el.sunResult.textContent = r.message; el.keep.hidden = true; return; }
    this.lastSighting = { offsetDeg: r.offsetDeg, uncertaintyDeg: r.uncertaintyDeg };
    const off = -r.offsetDeg;
    const within = Math.abs(off) <= r.uncertaintyDeg;
    el.sunResult.textContent = `The compass reads ${Math.abs(off).toFixed(1)}° ${off > 0 ? 'east' : 'west'} of the sun ± ${r.uncertaintyDeg.toFixed(1)}° (${axis === 'camera' ? 'through the camera' : 'by the top edge'})${within ? ': within the sighting\'s uncertainty, so no correction is needed.' : '.'}`;
    el.keep.hidden = false;
  }
}
