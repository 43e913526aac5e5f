/**
 * The shared tail of every heading path: the reference direction chosen from the tilt (flat:
 * the screen's top; upright: the camera), its tilt-compensated heading, the heading filter where
 * the path has no other, and the decision to draw nothing rather than a heading not believed.
 */
import { attitudeUpNorth } from '../attitude';
import { wrap180 } from '../angles';
import { updateAxisSelect } from '../axis-select';
import type { HeadingSource, NoHeadingReason } from '../engine-state';
import { resetHeadingFilter, updateHeadingFilter } from '../heading-filter';
import { norm3 } from '../norm3';
import type { TiltResult } from '../tilt';
import type { HeadingSettings } from './heading-correction';
import { defaultHeadingSettings } from './heading-correction';
import type { EngineParts } from './parts';

export interface ReferenceHeading {
  readonly settings: Readonly<HeadingSettings>;
  /** The source the heading filter was last fed from (the shown source may be `gnss`). */
  filterSource: HeadingSource;
  /** Running mean of the squared difference of raw and filtered heading, deg²: the filtered heading's scatter. */
  scatterVarDeg2: number;
}

export function createReferenceHeading(settings: Partial<HeadingSettings> = {}): ReferenceHeading {
  return { settings: { ...defaultHeadingSettings, ...settings }, filterSource: 'none', scatterVarDeg2: 0 };
}

/**
 * The reference direction's heading from a device-frame field (or north) `m` and up `a`, through
 * the heading filter when `filtered` (`settling`: gravity is still catching up with a new pose).
 * False (and no heading) when the direction has none.
 */
export function referenceHeading(
  p: EngineParts,
  out: TiltResult,
  tMs: number,
  m: Float64Array,
  a: Float64Array,
  source: HeadingSource,
  filtered: boolean,
  settling: boolean,
  restNoiseLimitDeg = Infinity,
): boolean {
  const st = p.state,
    r = p.reference;
  if (r.filterSource !== source) {
    // A new source may disagree with the old one by a few degrees: start the filter afresh.
    resetHeadingFilter(p.filter);
    r.scatterVarDeg2 = 0;
    r.filterSource = source;
  }
  st.source = source;
  chooseAxis(p, out, m, a);
  if (!out.valid) return withholdHeading(p, out.horizontalShare < p.tiltSettings.minHorizontalShare ? 'vertical-axis' : 'field-parallel-to-gravity');
  const prev = st.magneticHeadingDeg;
  const headingDeg = filtered ? updateHeadingFilter(p.filter, tMs, out.headingDeg, settling, restNoiseLimitDeg) : out.headingDeg;
  if (prev !== null && filtered) {
    const d = wrap180(out.headingDeg - headingDeg);
    r.scatterVarDeg2 += r.settings.scatterPerReading * (d * d - r.scatterVarDeg2);
  }
  st.magneticHeadingDeg = headingDeg;
  st.noHeadingReason = null;
  return true;
}

/** The axis from the tilt first (the tilt does not depend on the axis), then the heading of that axis; notes the tilt and up. */
function chooseAxis(p: EngineParts, out: TiltResult, m: Float64Array, a: Float64Array): void {
  const st = p.state;
  p.tiltFn(out, m, a, st.axis, st.screenAngleDeg, p.tiltSettings);
  const axis = updateAxisSelect(p.axisSelect, out.tiltDeg);
  if (axis !== st.axis) {
    st.axis = axis;
    p.tiltFn(out, m, a, axis, st.screenAngleDeg, p.tiltSettings);
  }
  st.tiltDeg = out.tiltDeg;
  const aNorm = norm3(a[0], a[1], a[2]);
  if (aNorm > 0) {
    st.upDeviceX = a[0] / aNorm;
    st.upDeviceY = a[1] / aNorm;
  }
}

/** The reference direction's heading from the fused attitude (no heading filter: the fusion is the filter). */
export function fusedHeading(p: EngineParts, tMs: number): boolean {
  const v = p.scratch;
  attitudeUpNorth(p.attitude, v.upDevice, v.northDevice);
  return referenceHeading(p, p.fusedTilt, tMs, v.northDevice, v.upDevice, p.correction.attitudeSource, false, false);
}

/**
 * No heading is better than a stale or ill-conditioned one: a reference direction that points
 * at the sky has no heading at all, and an old tilt gives a wrong one. Always false.
 */
export function withholdHeading(p: EngineParts, reason: NoHeadingReason): false {
  const st = p.state;
  st.noHeadingReason = reason;
  st.magneticHeadingDeg = null;
  st.headingDeg = null;
  st.accuracyDeg = null;
  if (!st.fused) p.correction.confirmed = false;
  resetHeadingFilter(p.filter);
  return false;
}

/**
 * Whether the stated accuracy is too wide to draw a heading at all; if so the heading is
 * withheld, blamed on the vertical axis (an upright phone's camera looking at the floor) when the
 * reference direction is nearly vertical, else on the field.
 */
export function tooUncertain(p: EngineParts, accuracyDeg: number, horizontalShare: number): boolean {
  const s = p.reference.settings;
  if (!(accuracyDeg > s.maxAccuracyDeg)) return false;
  withholdHeading(p, horizontalShare < s.verticalShare ? 'vertical-axis' : 'disturbed-field');
  return true;
}
