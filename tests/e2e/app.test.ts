/**
 * The built app in headless Chromium with virtual sensors: what a user sees, source by source.
 * Skipped where no Chromium is installed, except in CI, where it is required.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { PreviewServer } from 'vite';
import { chromium, type Browser } from 'playwright-core';
import { nodeMagneticModel } from '../../src/cli/node-model';
import {
  CHROME, CHROME_ARGS, ALL_PERMISSIONS, feedFor, feedUntil, flatQuaternion, flatReadings, haveChrome, headingData, headingError,
  near, openApp, serveBuiltApp, uprightReadings,
} from './harness';

if (process.env.CI && !haveChrome) throw new Error(`CI needs Chromium at ${CHROME} for the end-to-end tests (.ci/run installs it)`);

const model = nodeMagneticModel();
const declinationAt = (lat: number, lon: number) => model.fieldAt(lat, lon, 0, Date.now()).declinationDeg;
const BERLIN = { latitude: 52.52, longitude: 13.405 };
const CAPE_TOWN = { latitude: -33.9249, longitude: 18.4241 };

/** Init scripts that take APIs away, so each source path can be reached in one browser. */
function withoutMagnetometer() {
  delete (window as unknown as Record<string, unknown>).Magnetometer;
}
function withoutGenericSensors() {
  for (const k of ['Magnetometer', 'Accelerometer', 'Gyroscope', 'AbsoluteOrientationSensor', 'RelativeOrientationSensor']) delete (window as unknown as Record<string, unknown>)[k];
}

describe.skipIf(!haveChrome)('the app in Chromium', () => {
  let server: PreviewServer;
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ server, url } = await serveBuiltApp('dist-e2e'));
    browser = await chromium.launch({ executablePath: CHROME, args: CHROME_ARGS });
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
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

    it('upright: the heading is where the camera looks', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const d = await feedUntil(page, cdp, uprightReadings(120), near('magneticHeading', 120, 0.5));
      expect(d.source).toBe('magnetometer');
      await context.close();
    }, 60_000);

    it('landscape: the heading of the screen top as the user sees it', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      // Angle 90: the phone is turned counter-clockwise, its top edge 90° left of the screen's top.
      await cdp.send('Emulation.setDeviceMetricsOverride', { width: 800, height: 400, deviceScaleFactor: 1, mobile: true, screenOrientation: { type: 'landscapePrimary', angle: 90 } });
      await expect.poll(() => page.evaluate(() => screen.orientation.angle)).toBe(90);
      const d = await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 100, 0.5));
      expect(d.source).toBe('magnetometer');
      await context.close();
    }, 60_000);
  });

  async function open(overrides: ('magnetometer' | 'accelerometer' | 'absolute-orientation')[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
