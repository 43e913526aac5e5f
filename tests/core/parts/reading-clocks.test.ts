import { describe, expect, it } from 'vitest';
import {
  createReadingClocks,
  defaultReadingAgeSettings,
  gyroFresh,
  noiseStepS,
  restartClocks,
  withinMeasurementGap,
} from '../../../src/core/parts/reading-clocks';
import { partsWith } from '../../helpers/engine-parts';

describe('reading clocks: how old a reading may be', () => {
  it('a gyroscope that reads at 60 Hz is fresh at every 10 Hz magnetometer reading; one that stopped is not, from maxGyroAgeMs on', () => {
    const c = partsWith().clocks;
    const maxMs = defaultReadingAgeSettings.maxGyroAgeMs;
    expect(gyroFresh(c, 0)).toBe(false); // never read: no gyroscope
    let lastGyroTMs = 0;
    for (let t = 0; t <= 2000; t += 1000 / 60) {
      c.gyroTMs = t;
      lastGyroTMs = t;
      if (Math.round(t) % 100 === 0) expect(gyroFresh(c, t + 5)).toBe(true);
    }
    // It stops: fresh up to maxGyroAgeMs after its last reading, stale beyond.
    expect(gyroFresh(c, lastGyroTMs + maxMs)).toBe(true);
    expect(gyroFresh(c, lastGyroTMs + maxMs + 1)).toBe(false);
  });

  it('the age limit is the one set in the settings group `ages`', () => {
    const c = partsWith({ ages: { maxGyroAgeMs: 600 } }).clocks;
    c.gyroTMs = 1000;
    expect(gyroFresh(c, 1500)).toBe(true); // 500 ms: stale by default, fresh with 600
    expect(gyroFresh(c, 1601)).toBe(false);
    // The other ages keep their defaults.
    expect(c.settings.maxGravityAgeMs).toBe(defaultReadingAgeSettings.maxGravityAgeMs);
  });

  it('the gyroscope turns the drawn heading for measurementGapGyroAges gyroscope ages after a heading measurement, no longer', () => {
    const c = createReadingClocks({ maxGyroAgeMs: 200, measurementGapGyroAges: 3 });
    expect(withinMeasurementGap(c, 0)).toBe(false); // no measurement yet
    c.measurementTMs = 10_000;
    expect(withinMeasurementGap(c, 10_100)).toBe(true);
    expect(withinMeasurementGap(c, 10_599)).toBe(true);
    expect(withinMeasurementGap(c, 10_600)).toBe(false);
  });

  it('the noise step is the time since the previous heading measurement, in seconds, at most one', () => {
    const c = createReadingClocks();
    expect(noiseStepS(c, 5000)).toBe(1); // the first: no previous one, counted as a second
    expect(noiseStepS(c, 5100)).toBeCloseTo(0.1, 12); // 10 Hz
    expect(noiseStepS(c, 5120)).toBeCloseTo(0.02, 12); // 50 Hz
    expect(noiseStepS(c, 9120)).toBe(1); // a 4 s pause counts as one second
  });

  it('a clock reset forgets when each stream last read: the gyroscope is no longer fresh', () => {
    const c = createReadingClocks();
    c.magTMs = 1000;
    c.gyroTMs = 1000;
    c.orientationTMs = 1000;
    restartClocks(c);
    // After a reset the sensors' clock starts near 0 again: nothing from before may count as recent.
    expect(gyroFresh(c, 10)).toBe(false);
    expect(c.magTMs).toBe(-Infinity);
    expect(c.orientationTMs).toBe(-Infinity);
  });
});
