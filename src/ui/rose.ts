/**
 * The compass rose and its readout: DOM only. The one piece of arithmetic is easing the drawn
 * angle the short way round, and the bearing lock's offset.
 */
import { cardinal16, wrap180, wrap360 } from '../core';
import type { DrawState } from '../protocol/messages';
import { noHeadingWords } from './words';
import { type AngleUnit, NORTH_NAME, NORTH_TAG, type NorthReference, backBearingDeg, formatAngle, formatSignedDeg as signed, formatTurn, inNorth, toUnit } from '../nav/units';

const SVG = 'http://www.w3.org/2000/svg';

export function buildTicks(group: SVGGElement): void {
  for (let d = 0; d < 360; d += 10) {
    const major = d % 30 === 0;
    const line = document.createElementNS(SVG, 'line');
    line.setAttribute('class', major ? 'tick major' : 'tick');
    line.setAttribute('x1', '0'); line.setAttribute('x2', '0');
    line.setAttribute('y1', '-92'); line.setAttribute('y2', major ? '-80' : '-86');
    line.setAttribute('transform', `rotate(${d})`);
    group.appendChild(line);
  }
}

/** The numbers round the dial every 30°, in the chosen unit, between the cardinal letters. */
export function buildLabels(group: SVGGElement, unit: AngleUnit): void {
  group.replaceChildren();
  for (let d = 30; d < 360; d += 30) {
    if (d % 90 === 0) continue;
    const text = document.createElementNS(SVG, 'text');
    const r = 68, a = (d * Math.PI) / 180;
    text.setAttribute('class', 'num');
    text.setAttribute('x', (r * Math.sin(a)).toFixed(1));
    text.setAttribute('y', (-r * Math.cos(a) + 4).toFixed(1));
    text.textContent = String(Math.round(toUnit(d, unit)));
    group.appendChild(text);
  }
}

/** Whether a heading can be given in this north here: true and grid north need the declination (a position), grid also UTM. */
const northKnown = (north: NorthReference, declinationDeg: number | null, convergenceDeg: number | null) =>
  north === 'magnetic' || (declinationDeg !== null && (north === 'true' || convergenceDeg !== null));

const fmt = (v: number | null, digits = 2) => (v === null ? '' : v.toFixed(digits));

export interface RoseElements {
  dial: SVGGElement;
  heading: HTMLElement;
  digits: HTMLElement;
  cardinal: HTMLElement;
  north: HTMLElement;
  details: HTMLElement;
  warnings: HTMLElement;
  bearing: HTMLElement;
  bearingMark: SVGElement;
  spoken: HTMLElement;
  destinationMark: SVGElement;
  sunMark: SVGElement;
  moonMark: SVGElement;
  level: SVGElement;
  bubble: SVGElement;
}

/** How numbers are shown: the unit, the north they are from, and what that north needs. */
export interface ReadingView {
  unit: AngleUnit;
  north: NorthReference;
  /** UTM convergence at the position, degrees, or null (no position, or beyond UTM). */
  convergenceDeg: number | null;
  /** A kept sun correction, added to every heading and named in the details; 0 for none. */
  correctionDeg: number;
  correctionNote: string | null;
}

/** Marks on the dial: true bearings, or null for none. */
export interface DialMarks { destinationDeg: number | null; sunDeg: number | null; moonDeg: number | null }

/** A kept bearing, in the north it was taken in. */
export interface LockedBearing { deg: number; north: 'true' | 'magnetic' }

export class RoseView {
  private drawnDeg: number | null = null;
  private targetDeg: number | null = null;
  private lastSpokenMs = -Infinity;
  private lastSpokenText = '';
  private locked: LockedBearing | null = null;
  private last: DrawState | null = null;
  private stale = false;
  /** The sensor is silent: states that still come (the accelerometer drives the worker) carry an old heading. */
  private held = false;
  private detailsText = '';
  private view: ReadingView = { unit: 'deg', north: 'true', convergenceDeg: null, correctionDeg: 0, correctionNote: null };
  private marks: DialMarks = { destinationDeg: null, sunDeg: null, moonDeg: null };

  constructor(private readonly el: RoseElements, private readonly reducedMotion: boolean) {}

  /** The heading on screen now (a kept sun correction included), and in which north; null when none is shown. */
  shown(): LockedBearing | null {
    const s = this.last;
    if (!s || this.stale) return null;
    const c = this.view.correctionDeg;
    if (s.headingDeg !== null) return { deg: wrap360(s.headingDeg + c), north: 'true' };
    if (s.magneticHeadingDeg !== null) return { deg: wrap360(s.magneticHeadingDeg + c), north: 'magnetic' };
    return null;
  }

  /** The last state from the worker. */
  state(): DrawState | null { return this.last; }

  /** Locks the bearing shown now, or releases the lock. Returns whether a bearing is locked. */
  toggleLock(): boolean {
    this.locked = this.locked ? null : this.shown();
    this.render();
    return this.locked !== null;
  }

  /** Locks a given bearing (from a link, or typed): true degrees, or magnetic. */
  lockBearing(b: LockedBearing | null): void {
    this.locked = b;
    this.render();
  }

  lockedBearing(): LockedBearing | null { return this.locked; }

  /** How numbers are shown; told on every state, drawn only when it changed. */
  setView(v: ReadingView): void {
    const o = this.view;
    if (o.unit === v.unit && o.north === v.north && o.convergenceDeg === v.convergenceDeg && o.correctionDeg === v.correctionDeg && o.correctionNote === v.correctionNote) return;
    this.view = v;
    this.render();
  }

  /** The dial's marks; told on every state, moved only when one changed. */
  setMarks(m: DialMarks): void {
    const o = this.marks;
    if (o.destinationDeg === m.destinationDeg && o.sunDeg === m.sunDeg && o.moonDeg === m.moonDeg) return;
    this.marks = m;
    this.renderMarks();
  }

  /** A bearing (true or magnetic) in the chosen north; in true north when the chosen one is not known here. */
  private inView(b: LockedBearing, s: DrawState): { deg: number; north: NorthReference } {
    const want = this.view.north;
    if (b.north === 'magnetic') {
      if (want === 'magnetic' || s.declinationDeg === null) return { deg: b.deg, north: 'magnetic' };
      b = { deg: b.deg + s.declinationDeg, north: 'true' };
    }
    const d = inNorth(b.deg, want, s.declinationDeg, this.view.convergenceDeg);
    return d === null ? { deg: wrap360(b.deg), north: 'true' } : { deg: d, north: want };
  }

  /** "123° T", "2187 mil G": a bearing as the user reads it. */
  formatted(b: LockedBearing): string {
    const s = this.last;
    const v = s ? this.inView(b, s) : { deg: b.deg, north: b.north };
    return `${formatAngle(v.deg, this.view.unit)} ${NORTH_TAG[v.north]}`;
  }

  /** New state from the worker. */
  update(s: DrawState): void {
    this.last = s;
    if (!this.held) this.stale = false;
    this.render();
  }

  /**
   * The sensor went quiet (true): a heading that is not being measured is not shown, at once and
   * until it reads again (false) and a state made from its readings has come.
   */
  setStale(stale: boolean): void {
    this.held = stale;
    if (!stale || this.stale) return;
    this.stale = true;
    this.render();
  }

  private render(): void {
    const s = this.last;
    const el = this.el;
    const h = el.heading.dataset;
    const shown = this.shown();
    this.targetDeg = shown?.deg ?? null;
    h.trueHeading = this.stale || !s ? '' : fmt(s.headingDeg);
    h.magneticHeading = this.stale || !s ? '' : fmt(s.magneticHeadingDeg);
    h.declination = s ? fmt(s.declinationDeg) : '';
    h.source = shown === null || !s ? 'none' : s.source;
    h.accuracy = shown === null || !s || s.accuracyDeg === null ? '' : fmt(s.accuracyDeg, 1);
    h.fused = String(shown !== null && !!s?.fused);
    const inView = shown && s ? this.inView(shown, s) : null;
    el.digits.textContent = inView === null ? '---' : formatAngle(inView.deg, this.view.unit);
    h.shownNorth = inView?.north ?? '';
    // The north the number is from, named beside it (T, M, G).
    el.north.textContent = inView === null ? '' : NORTH_TAG[inView.north];
    h.shown = inView === null ? '' : toUnit(inView.deg, this.view.unit).toFixed(2);
    el.cardinal.textContent = shown === null ? '' : cardinal16(shown.deg);
    el.dial.classList.toggle('no-heading', shown === null);
    this.renderLevel(s);
    if (!s) return;

    // With no heading at all the chosen north is still named when it is known here, so a missing
    // heading (the accelerometer, say) is never put down to a missing position.
    const northRef = inView?.north ?? (northKnown(this.view.north, s.declinationDeg, this.view.convergenceDeg) ? this.view.north : 'magnetic');
    const north = NORTH_NAME[northRef].replace(/^./, (c) => c.toUpperCase())
      + (northRef === 'grid' && this.view.convergenceDeg !== null ? ` (convergence ${signed(this.view.convergenceDeg)})` : '');
    const decl = s.declinationDeg === null
      ? 'declination unknown: no position'
      : `declination ${signed(s.declinationDeg)}${s.declinationSource === 'manual' ? ' (set by hand)' : ''}`;
    const parts = [north, decl];
    if (shown !== null) parts.push(s.accuracyDeg === null ? 'accuracy not given by the phone' : `±${Math.max(1, Math.round(s.accuracyDeg))}°`);
    if (s.source === 'magnetometer') parts.push(`calibration ${s.calibration}`);
    else if (shown !== null && s.source !== 'gnss') parts.push(s.fused ? 'the phone\'s compass, checked against the gyroscope' : 'the phone\'s compass as it comes (no gyroscope)');
    if (s.declinationSource === 'wmm' && s.modelValidUntil) parts.push(`${s.modelName} until ${s.modelValidUntil.slice(0, 10)}`);
    if (this.view.correctionNote) parts.push(this.view.correctionNote);
    if (this.view.north !== northRef) parts.push(this.view.north === 'grid' ? 'grid north needs a position inside UTM (80°S–84°N)' : `${NORTH_NAME[this.view.north]} needs a position`);
    const details = parts.join(' · ');
    if (details !== this.detailsText) {
      // One unbreakable span per fact, so a narrow screen wraps between them, never inside a date.
      this.detailsText = details;
      el.details.replaceChildren(...parts.flatMap((p, i) => {
        const span = document.createElement('span');
        span.className = 'fact';
        span.textContent = p;
        return i === 0 ? [span] : [' · ', span];
      }));
    }

    const warn: string[] = [];
    const why = noHeadingWords(s.noHeadingReason);
    if (why) warn.push(why);
    if (s.noHeadingReason === 'disturbed-field') warn.push(`No heading: ${interferenceWhy(s)} Move away from metal, magnets and electronics; if it stays, calibrate (◎).`);
    else if (shown !== null && s.disturbed) warn.push(`Magnetic interference: ${interferenceWhy(s)} Move away from metal, magnets and electronics.`);
    if (shown !== null && s.accuracyDeg !== null && s.accuracyDeg > 15 && !s.disturbed) warn.push(`Low accuracy (±${Math.round(s.accuracyDeg)}°).`);
    if (s.modelOutOfRange && s.declinationSource === 'wmm') warn.push(`The magnetic model ${s.modelName ?? ''} does not cover today: update the app.`);
    el.warnings.textContent = warn.join(' ');

    this.renderBearing(s, shown);
    this.renderMarks();
    this.speak(shown, north);
  }

  /** The bubble of a level, while the phone is near flat: it floats to the high side. */
  private renderLevel(s: DrawState | null): void {
    const flat = s !== null && !this.stale && s.axis === 'screen-up' && s.tiltDeg < 20;
    this.el.level.setAttribute('visibility', flat ? 'visible' : 'hidden');
    if (!flat || !s) return;
    // Screen x/y from device x/y by the screen angle; the bubble goes up-slope, 12 units at 10° of tilt.
    const a = (s.screenAngleDeg * Math.PI) / 180, scale = 12 / Math.sin((10 * Math.PI) / 180);
    const x = s.upDeviceX * Math.cos(a) + s.upDeviceY * Math.sin(a), y = -s.upDeviceX * Math.sin(a) + s.upDeviceY * Math.cos(a);
    const r = Math.min(14, Math.hypot(x, y) * scale), ang = Math.atan2(y, x);
    this.el.bubble.setAttribute('cx', (r * Math.cos(ang)).toFixed(1));
    this.el.bubble.setAttribute('cy', (-r * Math.sin(ang)).toFixed(1));
    this.el.level.classList.toggle('level-ok', s.tiltDeg < 1);
  }

  /** Marks turn with the dial: their bearing from the dial's north (true, or magnetic without a position). */
  private renderMarks(): void {
    const s = this.last;
    const onDial = (deg: number | null): number | null => {
      if (deg === null || !s) return null;
      if (s.headingDeg !== null) return deg;
      return s.declinationDeg === null ? null : deg - s.declinationDeg;
    };
    const place = (mark: SVGElement, deg: number | null) => {
      const d = onDial(deg);
      mark.setAttribute('visibility', d === null ? 'hidden' : 'visible');
      if (d !== null) mark.setAttribute('transform', `rotate(${d.toFixed(2)})`);
    };
    place(this.el.destinationMark, this.marks.destinationDeg);
    place(this.el.sunMark, this.marks.sunDeg);
    place(this.el.moonMark, this.marks.moonDeg);
  }

  private renderBearing(s: DrawState, shown: LockedBearing | null): void {
    const el = this.el;
    const lock = this.locked;
    el.bearing.hidden = lock === null;
    el.bearingMark.setAttribute('visibility', lock ? 'visible' : 'hidden');
    if (!lock) { delete el.bearing.dataset.bearing; delete el.bearing.dataset.offBy; return; }
    el.bearingMark.setAttribute('transform', `rotate(${lock.deg.toFixed(2)})`);
    el.bearing.dataset.bearing = fmt(lock.deg);
    // A lock taken in one north, read in the other: convert through the declination.
    let now = shown;
    if (now && now.north !== lock.north && s.declinationDeg !== null) {
      now = { deg: now.deg + (lock.north === 'true' ? s.declinationDeg : -s.declinationDeg), north: lock.north };
    }
    const said = `Bearing ${this.formatted(lock)} · back ${this.formatted({ deg: backBearingDeg(lock.deg), north: lock.north })}`;
    if (!now || now.north !== lock.north) {
      el.bearing.dataset.offBy = '';
      el.bearing.textContent = said;
      return;
    }
    const off = wrap180(lock.deg - now.deg);
    el.bearing.dataset.offBy = off.toFixed(2);
    const n = Math.round(Math.abs(off));
    el.bearing.textContent = `${said} · ${n === 0 ? 'on course' : `turn ${formatTurn(off, this.view.unit)} ${off > 0 ? 'right' : 'left'}`}`;
  }

  /** aria-live at a calm rate: at most every 3 s, and only when what would be said changed. */
  private speak(shown: LockedBearing | null, north: string): void {
    const now = performance.now();
    if (now - this.lastSpokenMs < 3000) return;
    const text = shown === null ? 'No heading' : `${(Math.round(shown.deg / 5) * 5) % 360} degrees, ${cardinal16(shown.deg)}, ${north.toLowerCase()}`;
    if (text === this.lastSpokenText) return;
    this.lastSpokenMs = now;
    this.lastSpokenText = text;
    this.el.spoken.textContent = text;
  }

  /** On every animation frame: turns the dial towards the target the short way. */
  frame(dtMs: number): void {
    if (this.targetDeg === null) return;
    if (this.drawnDeg === null || this.reducedMotion) {
      this.drawnDeg = this.targetDeg;
    } else {
      const d = wrap180(this.targetDeg - this.drawnDeg);
      if (Math.abs(d) < 0.01) return;
      this.drawnDeg += d * Math.min(1, dtMs / 80);
    }
    // The dial turns against the heading so that its N points at north.
    this.el.dial.setAttribute('transform', `rotate(${(-this.drawnDeg).toFixed(2)})`);
  }
}

/** Why the field is distrusted, in words a user can act on. */
export function interferenceWhy(s: Pick<DrawState, 'disturbedReason' | 'fieldUt' | 'localFieldUt' | 'dipDeg' | 'localDipDeg' | 'expectedFieldUt' | 'source'>): string {
  const ref = Number.isFinite(s.localFieldUt) ? s.localFieldUt : s.expectedFieldUt;
  switch (s.disturbedReason) {
    case 'field-strength':
      if (ref === null || !(ref > 0)) return 'the field is not as strong as the Earth\'s.';
      return `the field is ${Math.round(Math.abs(s.fieldUt / ref - 1) * 100)}% ${s.fieldUt > ref ? 'stronger' : 'weaker'} than ${Number.isFinite(s.localFieldUt) ? 'it has been here' : 'the Earth\'s here'}.`;
    case 'dip':
      return Number.isFinite(s.localDipDeg)
        ? `the field dips ${Math.round(Math.abs(s.dipDeg - s.localDipDeg))}° ${s.dipDeg > s.localDipDeg ? 'more' : 'less'} than it has been here.`
        : 'the field dips at an angle the Earth\'s does not have here.';
    case 'sudden-change': return 'the field just jumped, as when a magnet or a car goes by.';
    case 'heading-innovation':
      // On the default paths the field is not seen, only the phone's own compass.
      return s.source === 'magnetometer' ? 'the field turned while the gyroscope says the phone did not.' : 'the phone\'s compass turned while the gyroscope says the phone did not; the gyroscope carries the heading.';
    default: return 'the field is not the Earth\'s.';
  }
}
