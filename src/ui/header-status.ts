/**
 * The header's one line: a plain status ("Compass ±3° · calibrated") that never wraps, instead of
 * the list of sensors (which the browser screen names). DOM only.
 */
import type { DrawState } from '../protocol/messages';

const CALIBRATION_WORDS: Record<string, string> = { good: 'calibrated', provisional: 'calibrating', none: 'not calibrated' };

/** The status for a state; `failure` is the sensor supervisor's word when no source runs. */
export function headerStatus(s: DrawState | null, shown: boolean, failure: string | null): string {
  if (failure) return failure;
  if (!s) return 'Starting…';
  if (s.source === 'gnss') return 'GNSS course (vehicle mode)';
  if (!shown) return s.disturbed || s.noHeadingReason === 'disturbed-field' ? 'No heading · interference' : 'No heading';
  const acc = s.accuracyDeg === null ? 'Compass' : `Compass ±${Math.max(1, Math.round(s.accuracyDeg))}°`;
  const how = s.disturbed
    ? 'interference'
    : s.source === 'magnetometer'
      ? (CALIBRATION_WORDS[s.calibration] ?? s.calibration)
      : s.fused
        ? 'phone’s own + gyroscope'
        : 'phone’s own';
  return `${acc} · ${how}`;
}

export class HeaderStatus {
  private text = '';
  constructor(private readonly el: HTMLElement) {}

  show(s: DrawState | null, shown: boolean, failure: string | null): void {
    const t = headerStatus(s, shown, failure);
    if (t === this.text) return;
    this.text = t;
    this.el.textContent = t;
  }
}
