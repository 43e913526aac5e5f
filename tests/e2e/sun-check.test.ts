/**
 * The sun check in the built app in headless Chromium (virtual sensors, geolocation, a fake back
 * camera): a compass 3° east of the truth is found so by the top edge and through the camera,
 * kept as a named correction, and dropped when the calibration changes.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser } from 'playwright-core';
import { skyAt } from '../../src/nav/sky';
import { ALL_PERMISSIONS, feedFor, feedUntil, flatReadings, haveChrome, headingError, keepFeeding, openApp, uprightReadings } from '../helpers/browser-harness';
import { data, launchOnApp, model, shown } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the sun check in Chromium', () => {
  let browser: Browser;
  let url: string;
  // A fake back camera (a test pattern), so the sun check's camera view can be opened.
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp(['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream']));
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  it('the sun check: a compass 3° east of the truth (a declination typed wrong) is found so, kept as a correction that is named, and dropped when the calibration changes', async () => {
    // A place where the sun is now 15–50° up, so the check can run whenever the test does.
    const now = Date.now();
    let place: { latitude: number; longitude: number; accuracy: number } | null = null;
    for (let lon = -180; lon < 180 && !place; lon += 5) {
      for (const lat of [0, 30, -30, 50]) {
        const a = skyAt(now + 60_000, lat, lon).sun.altitudeDeg;
        if (a > 15 && a < 50) {
          place = { latitude: lat, longitude: lon, accuracy: 10 };
          break;
        }
      }
    }
    expect(place).not.toBeNull();
    const f = model.fieldAt(place!.latitude, place!.longitude, 0, now);
    const field = { horizontalUt: f.horizontalIntensityUt, downUt: f.downUt };
    const { context, page, cdp } = await openApp(browser, url, {
      geolocation: place,
      overrides: ['magnetometer', 'accelerometer'],
      permissions: [...ALL_PERMISSIONS, 'camera'],
    });
    // The top edge physically at the sun (the phone goes on sensing while its user taps through
    // the dialogs): the compass, with the declination 3° too far east, reads 3° east of it.
    const sunAz = () => skyAt(Date.now(), place!.latitude, place!.longitude).sun.azimuthDeg;
    const aim = () => flatReadings(sunAz() - f.declinationDeg, field);
    let feeding = keepFeeding(page, cdp, aim());
    await page.click('#open-settings');
    await page.fill('#declination', (f.declinationDeg + 3).toFixed(2));
    await page.click('#save-declination');
    await page.keyboard.press('Escape');
    await feeding();
    await feedUntil(page, cdp, aim(), (x) => x.trueHeading !== '' && headingError(Number(x.trueHeading), sunAz() + 3) < 0.5, 15_000);
    feeding = keepFeeding(page, cdp, aim());
    await page.click('#open-navigate');
    await page.click('#open-sun-check');
    await expect.poll(() => page.textContent('#sun-now')).toMatch(/The sun is at \d+° T, \d+° above the horizon/);
    await feeding();
    // Held on the sun until the page has enough steady readings (it says "a moment longer" before), as a user would.
    let r = await data(page, 'sun-result');
    for (const until = Date.now() + 10_000; Date.now() < until; ) {
      await feedFor(page, cdp, aim(), 1500);
      await page.click('#sight');
      r = await data(page, 'sun-result');
      if (!/a moment longer/.test(r.text)) break;
    }
    expect(r.text).toMatch(/^The compass reads \d+\.\d° east of the sun ± \d+\.\d° \(by the top edge\)/);
    expect(Math.abs(Number(r.offset) - -3)).toBeLessThanOrEqual(Number(r.uncertainty));
    // Through the camera: the view opens behind the crosshair; upright, the camera on the sun.
    feeding = keepFeeding(page, cdp, aim());
    await page.click('#use-camera');
    await expect
      .poll(() => page.evaluate(() => (document.getElementById('sight-video') as HTMLVideoElement).videoWidth), { timeout: 10_000 })
      .toBeGreaterThan(0);
    expect(await page.isVisible('#sight-view')).toBe(true);
    await feeding();
    const upright = () => uprightReadings(sunAz() - f.declinationDeg, field);
    await feedUntil(page, cdp, upright(), (x) => x.trueHeading !== '' && headingError(Number(x.trueHeading), sunAz() + 3) < 0.5, 15_000);
    await feedFor(page, cdp, upright(), 1500);
    await page.click('#sight');
    const viaCamera = await data(page, 'sun-result');
    expect(viaCamera.text).toMatch(/east of the sun ± \d+\.\d° \(through the camera\)/);
    expect(Math.abs(Number(viaCamera.offset) - -3)).toBeLessThanOrEqual(Number(viaCamera.uncertainty));
    expect(Number(viaCamera.uncertainty)).toBeLessThan(Number(r.uncertainty));
    await feedUntil(page, cdp, aim(), (x) => x.trueHeading !== '' && headingError(Number(x.trueHeading), sunAz() + 3) < 0.5, 15_000);
    feeding = keepFeeding(page, cdp, aim());
    await page.click('#keep-correction');
    expect(await page.textContent('#correction-now')).toMatch(/corrected by −\d\.\d° ±\d\.\d°, measured just now/);
    await page.keyboard.press('Escape');
    // Closing the dialog stops the camera.
    await expect
      .poll(() =>
        page.evaluate(
          () =>
            (document.getElementById('sight-video') as HTMLVideoElement).srcObject === null &&
            !(document.getElementById('sun-check') as HTMLDialogElement).open,
        ),
      )
      .toBe(true);
    await feeding();
    await feedFor(page, cdp, aim(), 500);
    const corrected = await shown(page);
    expect(headingError(corrected.value, sunAz())).toBeLessThan(0.5);
    expect(await page.textContent('#details')).toMatch(/sun-corrected −\d\.\d° ±\d\.\d° \(just now\)/);
    // A new calibration: the correction no longer holds, and the page says so.
    await page.click('#open-calibration');
    await page.click('#calibration-reset');
    await page.click('#calibration-reset-confirm');
    await expect.poll(() => page.textContent('#status')).toMatch(/sun correction was dropped/);
    expect(await page.textContent('#details')).not.toMatch(/sun-corrected/);
    await context.close();
  }, 90_000);
});
