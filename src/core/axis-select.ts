/**
 * Automatic choice of the reference direction: the top of the screen while the phone is
 * nearer flat, the camera direction while it is nearer upright. A hysteresis band keeps it
 * from flipping back and forth at 45°, and because the tilt is measured from the screen plane
 * (|cos tilt|), tipping the phone past vertical stays on `camera`: no 180° flip.
 */
import type { Axis, AxisMode } from './frames';

export interface AxisSelectSettings {
  /** Half-width of the hysteresis band around 45° of elevation, degrees. */
  hysteresisDeg: number;
}

export const defaultAxisSelectSettings: Readonly<AxisSelectSettings> = { hysteresisDeg: 10 };

export interface AxisSelectState {
  settings: AxisSelectSettings;
  mode: AxisMode;
  axis: Axis;
  chosen: boolean;
}

export function createAxisSelect(mode: AxisMode = 'auto', settings: Partial<AxisSelectSettings> = {}): AxisSelectState {
  return { settings: { ...defaultAxisSelectSettings, ...settings }, mode, axis: mode === 'camera' ? 'camera' : 'screen-up', chosen: mode !== 'auto' };
}

/**
 * @param tiltDeg angle between the screen normal and up (0 flat screen up, 90 upright, 180 face down)
 * @returns the axis to use for this reading
 */
export function updateAxisSelect(s: AxisSelectState, tiltDeg: number): Axis {
  if (s.mode !== 'auto') return s.axis;
  if (!Number.isFinite(tiltDeg)) return s.axis;
  // Elevation of the screen plane out of the horizontal: 0 flat (either face), 90 upright.
  const uprightDeg = 90 - Math.abs(90 - tiltDeg);
  if (!s.chosen) {
    s.axis = uprightDeg > 45 ? 'camera' : 'screen-up';
    s.chosen = true;
  } else if (s.axis === 'screen-up' && uprightDeg > 45 + s.settings.hysteresisDeg) {
    s.axis = 'camera';
  } else if (s.axis === 'camera' && uprightDeg < 45 - s.settings.hysteresisDeg) {
    s.axis = 'screen-up';
  }
  return s.axis;
}
