/** The compass rose and readout: DOM only; the one piece of maths is easing the drawn angle the short way. */
import { cardinal16 } from '../core/angles';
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

const fmt = (v: number | null, digits = 1) => (v === null ? '' : v.toFixed(digits));

export class RoseView {
  private drawnDeg: number | null = null;
  private targetDeg: number | null = null;
  private lastLive = 0;

  constructor(
    private readonly dial: SVGGElement,
    private readonly heading: HTMLElement,
    private readonly digits: HTMLElement,
    private readonly cardinal: HTMLElement,
    private readonly details: HTMLElement,
    private readonly reducedMotion: boolean,
  ) {}

  /** New state from the worker. */
  update(s: DrawState): void {
    const shown = s.headingDeg ?? s.magneticHeadingDeg;
    this.targetDeg = shown;
    const h = this.heading.dataset;
    h.trueHeading = fmt(s.headingDeg, 2);
    h.magneticHeading = fmt(s.magneticHeadingDeg, 2);
    h.declination = fmt(s.declinationDeg, 2);
    h.source = shown === null ? 'none' : s.source;
    if (shown === null) {
      this.digits.textContent = '---';
      this.cardinal.textContent = '';
    } else {
      this.digits.textContent = `${Math.round(shown) % 360}°`;
      this.cardinal.textContent = cardinal16(shown);
    }
    const north = s.headingDeg !== null ? 'true north' : 'magnetic north';
    const decl = s.declinationDeg === null ? 'declination unknown' : `declination ${s.declinationDeg >= 0 ? '+' : ''}${s.declinationDeg.toFixed(1)}°`;
    const acc = s.accuracyDeg === null ? '' : ` · ±${Math.round(s.accuracyDeg)}°`;
    const expires = s.modelValidUntil ? ` · ${s.modelName ?? 'WMM'} valid until ${s.modelValidUntil}` : '';
    this.details.textContent = `${north} · ${decl}${acc}${expires}`;
    // aria-live: a calm rate, once every 3 s at most.
    const now = performance.now();
    if (now - this.lastLive > 3000) {
      this.lastLive = now;
      this.heading.setAttribute('aria-label', shown === null ? 'No heading' : `Heading ${Math.round(shown)} degrees ${cardinal16(shown)}, ${north}`);
    }
  }

  /** Called on every animation frame: turns the dial towards the target the short way. */
  frame(dtMs: number): void {
    if (this.targetDeg === null) return;
    if (this.drawnDeg === null || this.reducedMotion) {
      this.drawnDeg = this.targetDeg;
    } else {
      let d = this.targetDeg - this.drawnDeg;
      d = ((d % 360) + 540) % 360 - 180;
      this.drawnDeg += d * Math.min(1, dtMs / 80);
    }
    // The dial turns against the heading so that its N points at north.
    this.dial.setAttribute('transform', `rotate(${(-this.drawnDeg).toFixed(2)})`);
  }
}
