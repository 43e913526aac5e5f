/**
 * Diagnostics: the last minute of field strength, dip and heading, drawn on a canvas, so a user
 * can watch interference happen (a magnet going by shows as a spike in |B| and the dip).
 */
import type { DrawState } from '../protocol/messages';

const WINDOW_MS = 60_000;
const CAP = 600; // 10 Hz for a minute

export class DiagnosticsView {
  private readonly t = new Float64Array(CAP);
  private readonly field = new Float64Array(CAP);
  private readonly dip = new Float64Array(CAP);
  private readonly heading = new Float64Array(CAP);
  private readonly disturbed = new Uint8Array(CAP);
  private n = 0;
  private head = 0;
  private lastMs = -Infinity;

  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly summary: HTMLElement,
  ) {}

  /** Every state; sampled at 10 Hz into a one-minute ring. */
  add(s: DrawState, nowMs: number): void {
    if (nowMs - this.lastMs < 100 || s.fieldUt === 0) return;
    this.lastMs = nowMs;
    const i = this.head;
    this.t[i] = nowMs;
    this.field[i] = s.fieldUt;
    this.dip[i] = s.dipDeg;
    this.heading[i] = s.headingDeg ?? s.magneticHeadingDeg ?? NaN;
    this.disturbed[i] = s.disturbed ? 1 : 0;
    this.head = (i + 1) % CAP;
    this.n = Math.min(CAP, this.n + 1);
  }

  draw(nowMs: number, expectedFieldUt: number | null): void {
    const c = this.canvas,
      g = c.getContext('2d');
    if (!g) return;
    const w = c.width,
      h = c.height,
      strip = h / 3;
    g.fillStyle = '#000';
    g.fillRect(0, 0, w, h);
    g.font = '12px system-ui, sans-serif';
    const series: Array<[string, Float64Array, number, number, string]> = [
      ['|B| µT', this.field, 0, 100, '#4da3ff'],
      ['dip °', this.dip, -90, 90, '#b58cff'],
      ['heading °', this.heading, 0, 360, '#ff4d40'],
    ];
    series.forEach(([label, data, lo, hi, colour], k) => {
      const y0 = k * strip;
      g.strokeStyle = '#2a3240';
      g.strokeRect(0.5, y0 + 0.5, w - 1, strip - 1);
      // The scale: the strip's top and bottom values, and its middle as a faint line.
      g.beginPath();
      g.moveTo(0, y0 + strip / 2);
      g.lineTo(w, y0 + strip / 2);
      g.stroke();
      g.fillStyle = '#b8c4d2';
      g.fillText(label, 6, y0 + 14);
      g.textAlign = 'right';
      g.fillText(String(hi), w - 6, y0 + 14);
      g.fillText(String((lo + hi) / 2), w - 6, y0 + strip / 2 - 3);
      g.fillText(String(lo), w - 6, y0 + strip - 5);
      g.textAlign = 'left';
      if (k === 0 && expectedFieldUt) {
        // The field expected here (WMM): where |B| should sit.
        const ye = y0 + strip - ((expectedFieldUt - lo) / (hi - lo)) * strip;
        g.strokeStyle = '#3a4454';
        g.setLineDash([4, 4]);
        g.beginPath();
        g.moveTo(0, ye);
        g.lineTo(w, ye);
        g.stroke();
        g.setLineDash([]);
      }
      g.strokeStyle = colour;
      g.beginPath();
      let prev = NaN;
      for (let j = 0; j < this.n; j++) {
        const i = (this.head - this.n + j + CAP) % CAP;
        const x = w - ((nowMs - this.t[i]) / WINDOW_MS) * w;
        const v = data[i];
        if (x < 0 || !Number.isFinite(v)) {
          prev = NaN;
          continue;
        }
        const y = y0 + strip - ((Math.min(hi, Math.max(lo, v)) - lo) / (hi - lo)) * strip;
        if (Number.isNaN(prev) || (k === 2 && Math.abs(v - prev) > 180)) g.moveTo(x, y);
        else g.lineTo(x, y);
        prev = v;
      }
      g.stroke();
    });
    // The time scale: a faint line every 10 s, named every 30 s.
    g.strokeStyle = '#1b2330';
    g.fillStyle = '#b8c4d2';
    g.textAlign = 'center';
    for (let sec = 10; sec < WINDOW_MS / 1000; sec += 10) {
      const x = w - ((sec * 1000) / WINDOW_MS) * w;
      g.beginPath();
      g.moveTo(x, 0);
      g.lineTo(x, h);
      g.stroke();
      if (sec % 30 === 0) g.fillText(`−${sec} s`, x, h - 4);
    }
    g.textAlign = 'right';
    g.fillText('now', w - 6, h - 18);
    g.textAlign = 'left';
    const last = (this.head - 1 + CAP) % CAP;
    this.summary.textContent =
      this.n === 0
        ? 'No field readings yet (this sensor does not report the field).'
        : `|B| ${this.field[last].toFixed(1)} µT${expectedFieldUt ? ` (expected ${expectedFieldUt.toFixed(1)})` : ''} · dip ${this.dip[last].toFixed(1)}°${this.disturbed[last] ? ' · interference' : ''}`;
  }
}
