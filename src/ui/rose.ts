/**
 * The compass rose and its readout: DOM only. The one piece of arithmetic is easing the drawn
 * angle the short way round, and the bearing lock's offset.
 */
import { cardinal16, wrap180 } from '../core/angles';
import type { DrawState } from '../protocol/messages';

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

const fmt = (v: number | null, digits = 2) => (v === null ? '' : v.toFixed(digits));
const signed = (v: number) => `${v >= 0 ? '+' : '−'}${Math.abs(v).toFixed(1)}°`;

export interface RoseElements {
  dial: SVGGElement;
  heading: HTMLElement;
  digits: HTMLElement;
  cardinal: HTMLElement;
  details: HTMLElement;
  warnings: HTMLElement;
  bearing: HTMLElement;
  bearingMark: SVGElement;
  spoken: HTMLElement;
}

/** A kept bearing, in the north it was taken in. */
interface LockedBearing { deg: number; north: 'true' | 'magnetic' }

export class RoseView {
  private drawnDeg: number | null = null;
  private targetDeg: number | null = null;
  private lastSpokenMs = -Infinity;
  private lastSpokenText = '';
  private locked: LockedBearing | null = null;
  private last: DrawState | null = null;
  private stale = false;
  private detailsText = '';

  constructor(private readonly el: RoseElements, private readonly reducedMotion: boolean) {}

  /** The heading on screen now, and in which north; null when none is shown. */
  shown(): LockedBearing | null {
    const s = this.last;
    if (!s || this.stale) return null;
    if (s.headingDeg !== null) return { deg: s.headingDeg, north: 'true' };
    if (s.magneticHeadingDeg !== null) return { deg: s.magneticHeadingDeg, north: 'magnetic' };
    return null;
  }

  /** Locks the bearing shown now, or releases the lock. Returns whether a bearing is locked. */
  toggleLock(): boolean {
    this.locked = this.locked ? null : this.shown();
    this.render();
    return this.locked !== null;
  }

  /** New state from the worker. */
  update(s: DrawState): void {
    this.last = s;
    this.stale = false;
    this.render();
  }

  /** The sensor went quiet: a heading that is not being measured is not shown. */
  setStale(stale: boolean): void {
    if (stale === this.stale) return;
    this.stale = stale;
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
    el.digits.textContent = shown === null ? '---' : `${Math.round(shown.deg) % 360}°`;
    el.cardinal.textContent = shown === null ? '' : cardinal16(shown.deg);
    el.dial.classList.toggle('no-heading', shown === null);
    if (!s) return;

    const north = s.headingDeg !== null ? 'True north' : 'Magnetic north';
    const decl = s.declinationDeg === null
      ? 'declination unknown: no position'
      : `declination ${signed(s.declinationDeg)}${s.declinationSource === 'manual' ? ' (set by hand)' : ''}`;
    const parts = [north, decl];
    if (shown !== null) parts.push(s.accuracyDeg === null ? 'accuracy not given by the phone' : `±${Math.max(1, Math.round(s.accuracyDeg))}°`);
    if (s.source === 'magnetometer') parts.push(`calibration ${s.calibration}`);
    else if (shown !== null && s.source !== 'gnss') parts.push(s.fused ? 'the phone\'s compass, checked against the gyroscope' : 'the phone\'s compass as it comes (no gyroscope)');
    if (s.declinationSource === 'wmm' && s.modelValidUntil) parts.push(`${s.modelName} until ${s.modelValidUntil.slice(0, 10)}`);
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
    if (s.noHeadingReason === 'os-uncalibrated') warn.push('The phone’s compass needs calibrating: wave it in a figure eight.');
    else if (s.noHeadingReason === 'vertical-axis') warn.push('Tilt the phone a little: straight up or down has no heading.');
    if (s.noHeadingReason === 'disturbed-field') warn.push(`No heading: ${interferenceWhy(s)} Move away from metal, magnets and electronics; if it stays, calibrate (◎).`);
    else if (shown !== null && s.disturbed) warn.push(`Magnetic interference: ${interferenceWhy(s)} Move away from metal, magnets and electronics.`);
    if (shown !== null && s.accuracyDeg !== null && s.accuracyDeg > 15 && !s.disturbed) warn.push(`Low accuracy (±${Math.round(s.accuracyDeg)}°).`);
    if (s.modelOutOfRange && s.declinationSource === 'wmm') warn.push(`The magnetic model ${s.modelName ?? ''} does not cover today: update the app.`);
    el.warnings.textContent = warn.join(' ');

    this.renderBearing(s, shown);
    this.speak(shown, north);
  }

  private renderBearing(s: DrawState, shown: LockedBearing | null): void {
    const el = this.el;
    const lock = this.locked;
    el.bearing.hidden = lock === null;
    el.bearingMark.setAttribute('visibility', lock ? 'visible' : 'hidden');
    if (!lock) { delete el.bearing.dataset.bearing; delete el.bearing.dataset.offBy; return; }
    el.bearingMark.setAttribute('transform', `rotate(${lock.deg.toFixed(2)})`);
    el.bearing.dataset.bearing = fmt(lock.deg);
    const tag = lock.north === 'true' ? 'T' : 'M';
    // A lock taken in one north, read in the other: convert through the declination.
    let now = shown;
    if (now && now.north !== lock.north && s.declinationDeg !== null) {
      now = { deg: now.deg + (lock.north === 'true' ? s.declinationDeg : -s.declinationDeg), north: lock.north };
    }
    if (!now || now.north !== lock.north) {
      el.bearing.dataset.offBy = '';
      el.bearing.textContent = `Bearing ${Math.round(lock.deg) % 360}°${tag}`;
      return;
    }
    const off = wrap180(lock.deg - now.deg);
    el.bearing.dataset.offBy = off.toFixed(2);
    const n = Math.round(Math.abs(off));
    el.bearing.textContent = `Bearing ${Math.round(lock.deg) % 360}°${tag} · ${n === 0 ? 'on course' : `turn ${n}° ${off > 0 ? 'right' : 'left'}`}`;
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
