/**
 * The built app in headless Chromium with virtual sensors: the full path, the raw magnetometer
 * and accelerometer (with a gyroscope, fused), flat, upright, in landscape and beside a steel desk.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Browser } from 'playwright-core';
import { feedFor, feedUntil, flatReadings, haveChrome, headingError, near, openApp, type SensorType, uprightReadings } from '../helpers/browser-harness';
import { launchOnApp, BERLIN, declinationAt } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the app in Chromium: magnetometer + accelerometer', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  describe('magnetometer + accelerometer (the full path)', () => {
    it('flat in Berlin: the magnetic heading, plus the WMM declination for true north; then a turn the short way', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const decl = declinationAt(BERLIN.latitude, BERLIN.longitude);
      let d = await feedUntil(page, cdp, flatReadings(45), (x) => near('magneticHeading', 45, 0.5)(x) && x.declination !== '');
      expect(d.source).toBe('magnetometer');
      expect(d.badge).toMatch(/Magnetometer/);
      expect(Number(d.declination)).toBeCloseTo(decl, 1);
      expect(headingError(Number(d.trueHeading), 45 + decl)).toBeLessThan(0.5);
      expect(d.details).toMatch(/True north/);
      expect(d.details).toMatch(/WMM2025 until 2030-01-01/);
      expect(d.accuracy).not.toBe('');
      // Turn across north: 45° → 330° magnetic.
      d = await feedUntil(page, cdp, flatReadings(330), near('magneticHeading', 330, 0.5));
      expect(headingError(Number(d.trueHeading), 330 + decl)).toBeLessThan(0.5);
      await context.close();
    }, 60_000);

    it('a lasting disturbance without a gyroscope: flagged with the reason, held for a moment, then the needle follows a turn again (within 15 s), still flagged', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 10, 0.5));
      // Long enough for the engine to know the field of this place (its gates are wide until then).
      await feedFor(page, cdp, flatReadings(10), 6000);
      // A steel desk under the phone: 15 µT more field straight down, for good. The field is 30%
      // stronger than the place's, but bent little across the horizontal, so it can be followed.
      const desk = (h: number) => {
        const r = flatReadings(h);
        return { ...r, mag: [r.mag![0], r.mag![1], r.mag![2] - 15] };
      };
      const flagged = await feedUntil(page, cdp, desk(10), (x) => /^Magnetic interference: the field is \d+% stronger than it has been here/.test(x.warnings));
      expect(flagged.digits).not.toBe('---');
      // The user turns to 100° while the desk is still there: the page follows within 15 s.
      const start = Date.now();
      const turned = await feedUntil(page, cdp, desk(100), near('magneticHeading', 100, 5), 15_000);
      console.log(`followed the turn ${((Date.now() - start) / 1000).toFixed(1)} s after it, flagged: ${turned.warnings}`);
      expect(turned.warnings).toMatch(/Magnetic interference/);
      expect(Number(turned.accuracy)).toBeGreaterThan(5);
      await context.close();
    }, 60_000);

    it('with a gyroscope: the page fuses it (fused, and the source line says so); the turning between 10 Hz readings is tested in the engine (attitude.test.ts)', async () => {
      const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer', 'gyroscope'] });
      const d = await feedUntil(page, cdp, { ...flatReadings(200), gyro: [0, 0, 0.0001] }, (x) => near('magneticHeading', 200, 0.5)(x) && x.fused === 'true');
      expect(d.source).toBe('magnetometer');
      expect(d.badge).toMatch(/Magnetometer \+ accelerometer \+ gyroscope/);
      await context.close();
    }, 60_000);

    it('upright: the heading is where the camera looks', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const d = await feedUntil(page, cdp, uprightReadings(120), near('magneticHeading', 120, 0.5));
      expect(d.source).toBe('magnetometer');
      await context.close();
    }, 60_000);

    it('landscape: the heading of the screen top as the user sees it', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      // Angle 90: the phone is turned counter-clockwise, its top edge 90° left of the screen's top.
      await cdp.send('Emulation.setDeviceMetricsOverride', {
        width: 800,
        height: 400,
        deviceScaleFactor: 1,
        mobile: true,
        screenOrientation: { type: 'landscapePrimary', angle: 90 },
      });
      await expect.poll(() => page.evaluate(() => screen.orientation.angle)).toBe(90);
      const d = await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 100, 0.5));
      expect(d.source).toBe('magnetometer');
      await context.close();
    }, 60_000);
  });

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
