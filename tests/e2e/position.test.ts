/**
 * The built app in headless Chromium with virtual sensors: the position (from the fix, stored,
 * typed in, damaged, absent) and the declination it gives; and in a vehicle, the GNSS course.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Browser } from 'playwright-core';
import {
  ALL_PERMISSIONS,
  feedUntil,
  flatReadings,
  haveChrome,
  headingData,
  headingError,
  near,
  openApp,
  push,
  type SensorType,
} from '../helpers/browser-harness';
import { launchOnApp, BERLIN, CAPE_TOWN, CAPE_TOWN_FIELD, declinationAt, wrap } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the app in Chromium: position, declination and the GNSS course', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  describe('position and declination', () => {
    it('Cape Town: the declination follows the position (west, negative), is stored, and is there at once on the next start without a fix', async () => {
      const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { ...CAPE_TOWN, accuracy: 10 } });
      const { page, cdp } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer'] });
      const decl = declinationAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude);
      expect(decl).toBeLessThan(-20);
      let d = await feedUntil(page, cdp, flatReadings(0, CAPE_TOWN_FIELD), (x) => x.declination !== '' && x.magneticHeading !== '');
      expect(Number(d.declination)).toBeCloseTo(decl, 1);
      expect(headingError(Number(d.trueHeading), decl)).toBeLessThan(0.5);
      // The next start, with location now refused: the stored position gives true north at once.
      await context.clearPermissions();
      await context.grantPermissions(['accelerometer', 'gyroscope', 'magnetometer', 'screen-wake-lock']);
      await page.reload();
      // No sensor reading yet, and no fix: the declination is there from the stored position.
      await expect.poll(async () => (await headingData(page)).declination, { timeout: 3000 }).not.toBe('');
      expect(Number((await headingData(page)).declination)).toBeCloseTo(decl, 1);
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Location refused: using the position from/);
      await context.close();
    }, 60_000);

    it('no position at all: magnetic north, and it says so; a position or a declination typed in makes it true north', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer'], {
        permissions: ['accelerometer', 'gyroscope', 'magnetometer'],
        geolocation: null,
      });
      let d = await feedUntil(page, cdp, flatReadings(100), near('magneticHeading', 100, 0.5));
      expect(d.trueHeading).toBe('');
      expect(d.details).toMatch(/Magnetic north · declination unknown/);
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Location refused: showing magnetic north/);
      // By hand: a bad entry is refused with the reason, a good one is used.
      await page.click('#open-settings');
      await page.fill('#declination', 'east-ish');
      await page.click('#save-declination');
      await expect.poll(() => page.textContent('#declination-error')).toMatch(/Enter the declination/);
      await page.fill('#declination', '−7,5');
      await page.click('#save-declination');
      d = await feedUntil(page, cdp, flatReadings(100), (x) => x.declination !== '');
      expect(Number(d.declination)).toBeCloseTo(-7.5, 5);
      expect(Number(d.trueHeading)).toBeCloseTo(92.5, 0);
      expect(d.details).toMatch(/set by hand/);
      // Back to automatic, then a position typed in: the WMM declination there.
      await page.click('#open-settings');
      await page.click('#auto-declination');
      await page.click('#open-settings');
      await page.fill('#lat', '-33.9249');
      await page.fill('#lon', '18.4241');
      await page.click('#save-position');
      d = await feedUntil(page, cdp, flatReadings(100), (x) => x.declination !== '' && Number(x.declination) < -20);
      expect(Number(d.declination)).toBeCloseTo(declinationAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude), 1);
      await context.close();
    }, 60_000);

    it('a damaged stored position is ignored with a message, and the app still runs', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer'], {
        permissions: ['accelerometer', 'gyroscope', 'magnetometer'],
        geolocation: null,
        init: () => {
          if (!sessionStorage.getItem('seeded')) {
            sessionStorage.setItem('seeded', '1');
            localStorage.setItem('compass.position.v1', '{"latDeg": "north", "lonDeg": 999');
          }
        },
      });
      await expect.poll(async () => (await headingData(page)).status).toMatch(/damaged and has been ignored/);
      await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 10, 0.5));
      expect(await page.evaluate(() => localStorage.getItem('compass.position.v1'))).toBeNull();
      await context.close();
    }, 60_000);
  });

  describe('in a vehicle', () => {
    it('moving fast: the GNSS course is offered with the difference; tapping it shows the course, source gnss', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      // Driving at 20 m/s on a course of 100° true; fixes once a second (each override is a new fix).
      let lat = BERLIN.latitude;
      const drive = async (ms: number) => {
        const until = Date.now() + ms;
        while (Date.now() < until) {
          lat += 0.0001;
          await cdp.send('Emulation.setGeolocationOverride', { latitude: lat, longitude: BERLIN.longitude, accuracy: 5, heading: 100, speed: 20 });
          for (let i = 0; i < 5; i++) {
            await push(cdp, flatReadings(30));
            await page.waitForTimeout(110);
          }
        }
      };
      await drive(5000);
      await expect.poll(() => page.isVisible('#course'), { timeout: 10_000 }).toBe(true);
      expect(await page.textContent('#course-text')).toMatch(/Moving at 72 km\/h · GNSS course 100° · the compass differs by \d+°/);
      const decl = declinationAt(lat, BERLIN.longitude);
      expect(Number(await page.getAttribute('#course', 'data-difference'))).toBeCloseTo(wrap(30 + decl - 100), 0);
      await page.click('#course-toggle');
      await drive(1500);
      const d = await headingData(page);
      expect(d.source).toBe('gnss');
      expect(Number(d.trueHeading)).toBeCloseTo(100, 5);
      expect(await page.textContent('#course-text')).toMatch(/showing the GNSS course/);
      await context.close();
    }, 60_000);
  });

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
