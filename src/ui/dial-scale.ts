/**
 * The dial's scale in the chosen unit: ticks and numbers at round values of that unit (every
 * 30° or 10°; every 500 or 100 mil; every 50 or 10 gon), so that the ring reads in the same unit
 * as the digits. Pure.
 */
import { ANGLE_UNITS, type AngleUnit } from '../nav/units';

/** Minor tick, major tick (numbered), in the unit. */
const STEPS: Record<AngleUnit, [number, number]> = {
  deg: [10, 30],
  'mil-nato': [100, 500],
  'mil-6000': [100, 500],
  'mil-6300': [100, 500],
  grad: [10, 50],
};

export interface Tick {
  deg: number;
  major: boolean;
}
export interface ScaleLabel {
  deg: number;
  text: string;
}

/** Every tick round the dial, as the dial angle in degrees (0 = the dial's north, clockwise). */
export function scaleTicks(unit: AngleUnit): Tick[] {
  const [minor, major] = STEPS[unit],
    turn = ANGLE_UNITS[unit].perTurn;
  const out: Tick[] = [];
  for (let v = 0; v < turn; v += minor) out.push({ deg: (v * 360) / turn, major: v % major === 0 });
  return out;
}

/** The numbers round the dial (not at 0, where the N is), each at its dial angle. */
export function scaleLabels(unit: AngleUnit): ScaleLabel[] {
  const [, major] = STEPS[unit],
    turn = ANGLE_UNITS[unit].perTurn;
  const out: ScaleLabel[] = [];
  for (let v = major; v < turn; v += major) out.push({ deg: (v * 360) / turn, text: String(v) });
  return out;
}
