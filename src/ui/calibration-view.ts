/**
 * The guided calibration screen: two discs (the field towards the screen's front and its
 * back) of rings and sectors, one cell per orientation bin, lit as samples arrive; a progress
 * figure and one line of instruction. DOM only.
 */
import { count } from './words';
import type { DrawState } from '../protocol/messages';

const SVG = 'http://www.w3.org/2000/svg';

function cellPath(r0: number, r1: number, a0: number, a1: number): string {
  const p = (r: number, a: number) => `${(r * Math.sin(a)).toFixed(2)},${(-r * Math.cos(a)).toFixed(2)}`;
  return r0 === 0
    ? `M0,0 L${p(r1, a0)} A${r1},${r1} 0 0 1 ${p(r1, a1)} Z`
    : `M${p(r0, a0)} L${p(r1, a0)} A${r1},${r1} 0 0 1 ${p(r1, a1)} L${p(r0, a1)} A${r0},${r0} 0 0 0 ${p(r0, a0)} Z`;
}

export class CalibrationView {
  private cells: SVGPathElement[] = [];
  private layout = '';

  constructor(private readonly el: { front: SVGGElement; back: SVGGElement; progress: HTMLElement; instructions: HTMLElement; result: HTMLElement }) {}

  private build(bands: number, sectors: number): void {
    const key = `${bands}x${sectors}`;
    if (key === this.layout) return;
    this.layout = key;
    this.el.front.replaceChildren();
    this.el.back.replaceChildren();
    this.cells = [];
    const half = bands / 2;
    const ringWidth = 46 / half;
    for (let b = 0; b < bands; b++) {
      // Band 0 is the field along −z (the back's pole), band bands−1 along +z (the front's pole).
      const front = b >= half;
      const ring = front ? bands - 1 - b : b; // 0 = pole, at the centre
      for (let s = 0; s < sectors; s++) {
        const path = document.createElementNS(SVG, 'path');
        const a0 = (s / sectors) * 2 * Math.PI,
          a1 = ((s + 1) / sectors) * 2 * Math.PI;
        path.setAttribute('d', cellPath(ring * ringWidth, (ring + 1) * ringWidth, a0, a1));
        path.setAttribute('class', 'cell');
        (front ? this.el.front : this.el.back).appendChild(path);
        this.cells.push(path);
      }
    }
  }

  update(s: DrawState): void {
    const el = this.el;
    if (s.source !== 'magnetometer' && s.source !== 'none') {
      el.progress.textContent = '';
      el.instructions.textContent = 'This sensor is calibrated by the phone itself. If the compass seems off, wave the phone slowly in a figure eight.';
      el.result.textContent = '';
      return;
    }
    if (s.coverageBins && s.coverageBands > 0) {
      this.build(s.coverageBands, s.coverageSectors);
      s.coverageBins.forEach((n, i) => this.cells[i]?.setAttribute('class', n > 0 ? (n > 1 ? 'cell full' : 'cell some') : 'cell'));
    }
    const pct = Math.round(s.calibrationCoverage * 100);
    el.progress.textContent = `${pct}% of orientations · ${count(s.calibrationSamples, 'sample')}`;
    el.progress.dataset.coverage = String(s.calibrationCoverage);
    const good = s.calibration === 'good';
    el.instructions.textContent = good
      ? 'Done. You can close this screen; the compass keeps checking its calibration in the background.'
      : s.calibrationSamples < 30
        ? 'Turn the phone slowly through every orientation: tip it forwards and back, roll it onto each side, turn it face down.'
        : 'Keep turning: aim for the dark cells. Away from metal, magnets and electronics.';
    el.result.dataset.quality = s.calibration;
    el.result.textContent =
      s.calibration === 'none'
        ? 'Not calibrated yet.'
        : `Calibration ${s.calibration}: ${s.calibrationSolver}-parameter fit, fit error ${s.calibrationFitErrorPercent?.toFixed(1) ?? '?'}%.`;
  }
}
