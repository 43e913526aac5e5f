/**
 * Synthetic traces with truth: turns of 90° (across the seam too), hand tremor and sensor
 * noise, at places from the equator to 78°N, at 50 Hz and at Chrome's 10 Hz / 60 Hz.
 * 1.5 s after each turn the replayed true heading must be within 0.5° RMS and 2° at worst.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { readTrace } from '../../src/core/trace';
import { nodeMagneticModel } from '../../src/node/node-model';
import { holdWindows, makeSyntheticTrace, syntheticSpecs } from '../../src/sim/synthetic-traces';
import { replayRows, scoreWindow } from '../helpers/score';

const specs = syntheticSpecs();

describe('synthetic traces', () => {
  it('the committed files are exactly what the generator makes', () => {
    for (const spec of specs) {
      const committed = readFileSync(new URL(`./synthetic/${spec.name}.trace.json`, import.meta.url), 'utf8');
      expect(committed).toBe(JSON.stringify(makeSyntheticTrace(spec, nodeMagneticModel().fieldAt)) + '\n');
    }
  });

  it.each(specs.map((s) => [s.name, s] as const))('%s: settled 1.5 s after each turn', (name, spec) => {
    const file = `tests/traces/synthetic/${name}.trace.json`;
    const trace = readTrace(JSON.parse(readFileSync(new URL(`./synthetic/${name}.trace.json`, import.meta.url), 'utf8')), file);
    const rows = replayRows(trace);
    let n = 0, sum2 = 0, max = 0, missing = 0;
    for (const w of holdWindows(spec).slice(1)) {
      const s = scoreWindow(rows, w.startMs + 1500, w.endMs);
      n += s.n; sum2 += s.rmsDeg ** 2 * s.n; max = Math.max(max, s.maxDeg); missing += s.missing;
    }
    const rms = Math.sqrt(sum2 / n);
    console.log(`${name}: ${n} readings after settling, RMS ${rms.toFixed(2)}°, worst ${max.toFixed(2)}°`);
    expect(missing).toBe(0);
    expect(rows.every((r) => r.headingDeg === null || (r.headingDeg >= 0 && r.headingDeg < 360))).toBe(true);
    if (spec.place.lat > 75 && spec.magHz < 50) {
      // 78°N at Chrome's 10 Hz: the horizontal field is 7 µT, so one reading with 0.4 µT of
      // noise is worth 3.2°, and 15 readings in 1.5 s average to 0.8° at best;
      // docs/algorithms/heading-filter.md states this shortfall (these traces have no gyroscope). Bound it at that.
      expect(rms).toBeLessThan(1);
      expect(max).toBeLessThanOrEqual(2);
    } else {
      expect(rms).toBeLessThanOrEqual(0.5);
      expect(max).toBeLessThanOrEqual(2);
    }
  });
});

describe('the reference direction (`compass replay --axis`)', () => {
  const load = (name: string) => readTrace(JSON.parse(readFileSync(new URL(`./synthetic/${name}.trace.json`, import.meta.url), 'utf8')), name);
  const headingDiff = (a: number, b: number) => Math.abs(((a - b + 540) % 360) - 180);

  it('auto picks screen-up for a phone held flat and the camera for one held upright, on every reading; forcing the camera on the upright one changes nothing', () => {
    expect(new Set(replayRows(load('espoo-flat-chrome')).map((r) => r.axis))).toEqual(new Set(['screen-up']));
    const upright = load('espoo-upright-camera-chrome');
    const auto = replayRows(upright);
    expect(new Set(auto.map((r) => r.axis))).toEqual(new Set(['camera']));
    expect(replayRows(upright, { axisMode: 'camera' })).toEqual(auto);
  });

  it('forced to screen-up on the upright phone: the top edge\'s heading, which at 82° (leaning away) points where the camera looks, so it agrees roughly', () => {
    const upright = load('espoo-upright-camera-chrome');
    const forced = replayRows(upright, { axisMode: 'screen-up' });
    expect(new Set(forced.map((r) => r.axis))).toEqual(new Set(['screen-up']));
    const cam = replayRows(upright).at(-1)!, top = forced.at(-1)!;
    console.log(`upright at 82°: the camera's heading ${cam.headingDeg!.toFixed(1)}°, the top edge's ${top.headingDeg!.toFixed(1)}°`);
    // Only past vertical would the top edge's shadow flip to the other side.
    expect(headingDiff(top.headingDeg!, cam.headingDeg!)).toBeLessThan(10);
  });
});
