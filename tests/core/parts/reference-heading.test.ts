import { describe, expect, it } from 'vitest';
import { startAttitude } from '../../../src/core/parts/heading-correction';
import type { EngineParts } from '../../../src/core/parts/parts';
import { fusedHeading, referenceHeading, tooUncertain, withholdHeading } from '../../../src/core/parts/reference-heading';
import { type V3, attitude, headingError, readings, referenceDevice, trueHeadingOf, worldField } from '../../../src/sim/scenario';
import { partsWith } from '../../helpers/engine-parts';

/** A place with no declination (magnetic north is true north), a dip of 65° and 50 µT. */
const FIELD = worldField(0, 65, 50);

/** The heading of one still reading in attitude `r`, through the reference heading (unfiltered unless asked). */
function headingIn(p: EngineParts, r: ReturnType<typeof attitude>, tMs = 0, filtered = false, field: V3 = FIELD): boolean {
  const { mag, acc } = readings(r, field);
  return referenceHeading(p, p.tilt, tMs, Float64Array.from(mag), Float64Array.from(acc), 'magnetometer', filtered, false);
}

describe('reference heading: the direction chosen from the tilt, and its heading', () => {
  it("a flat phone whose top points at magnetic 30° gives magnetic heading 30°, of the screen's top", () => {
    const p = partsWith();
    expect(headingIn(p, attitude(30, 0, 0))).toBe(true);
    expect(p.state.axis).toBe('screen-up');
    expect(headingError(p.state.magneticHeadingDeg, 30)).toBeLessThan(1e-9);
    expect(p.state.noHeadingReason).toBeNull();
    expect(p.state.tiltDeg).toBeCloseTo(0, 9);
  });

  it("a tilted phone is tilt-compensated: the heading is the top edge's, not the field's in the screen plane", () => {
    const p = partsWith();
    const r = attitude(200, 25, -30);
    expect(headingIn(p, r)).toBe(true);
    expect(headingError(p.state.magneticHeadingDeg, trueHeadingOf(r, referenceDevice('screen-up', 0))!)).toBeLessThan(1e-9);
  });

  it('an upright phone picks the camera axis, and its heading is where the camera looks', () => {
    const p = partsWith();
    // Tipped just past upright (screen facing a little down): the camera looks at 75°, the top edge's
    // horizontal part points the other way, at 255°.
    const r = attitude(75, 100, 0);
    expect(headingIn(p, r)).toBe(true);
    expect(p.state.axis).toBe('camera');
    const camera = trueHeadingOf(r, referenceDevice('camera', 0))!;
    expect(headingError(p.state.magneticHeadingDeg, camera)).toBeLessThan(1e-9);
    expect(headingError(camera, 75)).toBeLessThan(1e-9);
    expect(headingError(trueHeadingOf(r, referenceDevice('screen-up', 0)), 255)).toBeLessThan(1e-9);
  });

  it("in landscape (screen turned 90°) the screen's top is the device's side edge", () => {
    const p = partsWith();
    p.state.screenAngleDeg = 90;
    const r = attitude(10, 5, 5);
    expect(headingIn(p, r)).toBe(true);
    expect(headingError(p.state.magneticHeadingDeg, trueHeadingOf(r, referenceDevice('screen-up', 90))!)).toBeLessThan(1e-9);
  });

  it('a camera forced on a flat phone looks at the floor: no heading, blamed on the vertical axis', () => {
    const p = partsWith({ axisMode: 'camera' });
    p.state.magneticHeadingDeg = 42; // a heading from before must not survive
    expect(headingIn(p, attitude(30, 0, 0))).toBe(false);
    expect(p.state.magneticHeadingDeg).toBeNull();
    expect(p.state.noHeadingReason).toBe('vertical-axis');
  });

  it('at the magnetic pole (field along gravity) there is no heading', () => {
    const p = partsWith();
    expect(headingIn(p, attitude(30, 0, 0), 0, false, worldField(0, 89.9, 55))).toBe(false);
    expect(headingError(p.state.magneticHeadingDeg, 30)).toBe(Infinity);
    // After a level reading elsewhere the reason is the field's.
    headingIn(p, attitude(30, 0, 0));
    expect(headingIn(p, attitude(30, 0, 0), 100, false, worldField(0, 89.9, 55))).toBe(false);
    expect(p.state.noHeadingReason).toBe('field-parallel-to-gravity');
  });

  // Was a bug: tilt.ts returned `valid = false` for a field along gravity before it computed the
  // reference direction's horizontal share, and the reason is chosen from that share, so the
  // first reading at the pole (a fresh TiltResult, share 0) blamed the vertical axis of a level phone.
  it('the first reading at the magnetic pole blames the field, not the (level) reference direction', () => {
    const p = partsWith();
    headingIn(p, attitude(30, 0, 0), 0, false, worldField(0, 89.9, 55));
    expect(p.state.noHeadingReason).toBe('field-parallel-to-gravity');
  });

  it('filtered, a still phone settles on its true heading; a new source restarts the filter at its own heading', () => {
    const p = partsWith();
    for (let t = 0; t <= 2000; t += 100) headingIn(p, attitude(30, 0, 0), t, true);
    expect(headingError(p.state.magneticHeadingDeg, 30)).toBeLessThan(1e-6);
    // The platform says 33° (a few degrees from the field's): its first heading is its own, not a blend.
    const { mag, acc } = readings(attitude(33, 0, 0), FIELD);
    referenceHeading(p, p.tilt, 2100, Float64Array.from(mag), Float64Array.from(acc), 'absolute-orientation', true, false);
    expect(p.state.source).toBe('absolute-orientation');
    expect(headingError(p.state.magneticHeadingDeg, 33)).toBeLessThan(1e-6);
  });

  it("the fused attitude's heading is the reference direction's heading in that attitude", () => {
    const p = partsWith();
    const r = attitude(290, 15, 10);
    const { mag, acc } = readings(r, FIELD);
    expect(startAttitude(p, 0, acc[0], acc[1], acc[2], mag[0], mag[1], mag[2])).toBe(true);
    expect(fusedHeading(p, 0)).toBe(true);
    expect(headingError(p.state.magneticHeadingDeg, trueHeadingOf(r, referenceDevice('screen-up', 0))!)).toBeLessThan(1e-6);
  });

  it('withholding leaves no heading, no true heading and no accuracy, with the reason', () => {
    const p = partsWith();
    headingIn(p, attitude(30, 0, 0));
    p.state.headingDeg = 35;
    p.state.accuracyDeg = 5;
    expect(withholdHeading(p, 'stale-accelerometer')).toBe(false);
    expect(p.state.magneticHeadingDeg).toBeNull();
    expect(p.state.headingDeg).toBeNull();
    expect(p.state.accuracyDeg).toBeNull();
    expect(p.state.noHeadingReason).toBe('stale-accelerometer');
  });

  it('a heading whose ± would be wider than maxAccuracyDeg is not drawn; the reason follows the direction', () => {
    const p = partsWith({ heading: { maxAccuracyDeg: 60 } });
    headingIn(p, attitude(30, 0, 0));
    expect(tooUncertain(p, 45, 1)).toBe(false);
    expect(headingError(p.state.magneticHeadingDeg, 30)).toBeLessThan(1e-9);
    expect(tooUncertain(p, 75, 1)).toBe(true); // wider than the 60 set, narrower than the default 90
    expect(p.state.magneticHeadingDeg).toBeNull();
    expect(p.state.noHeadingReason).toBe('disturbed-field');
    headingIn(p, attitude(30, 0, 0));
    expect(tooUncertain(p, 75, 0.2)).toBe(true); // nearly vertical reference direction
    expect(p.state.noHeadingReason).toBe('vertical-axis');
  });
});
