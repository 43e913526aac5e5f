/**
 * The page's calibration record (issue #20, item 2): an imported or stored calibration passes
 * the same soft-iron check as the command's, and the "made on another device" check is never
 * skipped: a record that names no device is treated as from an unknown one.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { parseImport, readRecord, toStored } from '../../src/page/calibration-store';

const good = {
  format: 'compass-calibration',
  version: 1,
  solver: '10',
  offset: [10, -5, 40],
  softIron: [
    [1.05, 0.02, 0],
    [0.02, 0.97, 0],
    [0, 0, 0.98],
  ],
  fieldStrength: 49.8,
  fitErrorPercent: 1.1,
  samplesUsed: 200,
  coverage: 0.8,
  quality: 'good',
  savedAt: '2026-12-01T10:00:00.000Z',
};

describe('the calibration record on the page', () => {
  // What a phone's browser tells a page; deviceKey() is made from these.
  beforeEach(() => {
    vi.stubGlobal('navigator', { userAgent: 'Mozilla/5.0 (Linux; Android 14; Pixel 8) Chrome/131.0.0.0 Mobile' });
    vi.stubGlobal('screen', { width: 412, height: 915 });
    vi.stubGlobal('devicePixelRatio', 2.625);
  });
  afterEach(() => vi.unstubAllGlobals());

  it('a stored record made on this phone is used; the same record written on another phone is not', () => {
    const cal = parseImport(JSON.stringify(good), 'good.json').calibration!;
    const stored = JSON.parse(JSON.stringify(toStored(cal)));
    expect(readRecord(stored, 'The stored calibration', true).calibration).not.toBeNull();
    vi.stubGlobal('navigator', { userAgent: 'Mozilla/5.0 (iPhone; CPU iPhone OS 18_1 like Mac OS X) Safari/604.1' });
    const other = readRecord(stored, 'The stored calibration', true);
    expect(other.calibration).toBeNull();
    expect(other.message).toMatch(/made on another device; it was ignored/);
  });

  it('a stored record without a device field is treated as from an unknown device, and the message says so', () => {
    const r = readRecord({ ...good }, 'The stored calibration', true);
    expect(r.calibration).toBeNull();
    expect(r.message).toMatch(/does not say which device it was made on.*ignored/);
  });

  it('Import (which any phone may do, from a file) refuses a singular or mirroring soft iron with the reason, and takes a sound one', () => {
    const singular = parseImport(
      JSON.stringify({
        ...good,
        softIron: [
          [1, 1, 0],
          [1, 1, 0],
          [0, 0, 1],
        ],
      }),
      'singular.json',
    );
    expect(singular.calibration).toBeNull();
    expect(singular.message).toMatch(/^singular\.json: softIron must be positive definite/);
    const swapped = parseImport(
      JSON.stringify({
        ...good,
        softIron: [
          [0, 1, 0],
          [1, 0, 0],
          [0, 0, 1],
        ],
      }),
      'swapped.json',
    );
    expect(swapped.calibration).toBeNull();
    expect(swapped.message).toMatch(/positive definite/);
    expect(parseImport(JSON.stringify(good), 'good.json').calibration).not.toBeNull();
  });

  it('a stored record with a singular soft iron, even from this phone, is refused on load', () => {
    const stored = {
      ...JSON.parse(JSON.stringify(toStored(parseImport(JSON.stringify(good), 'good.json').calibration!))),
      softIron: [
        [1, 1, 0],
        [1, 1, 0],
        [0, 0, 1],
      ],
    };
    const r = readRecord(stored, 'The stored calibration', true);
    expect(r.calibration).toBeNull();
    expect(r.message).toMatch(/^The stored calibration: softIron must be positive definite.*It was ignored/);
  });
});
