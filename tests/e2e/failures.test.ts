/**
 * The built app in headless Chromium with virtual sensors: when the sensors are missing, refused,
 * blocked, withdrawn, hidden or stop, and over an insecure connection: no needle, and a message
 * that says what to do.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Browser, chromium } from 'playwright-core';
import {
  ALL_PERMISSIONS,
  CHROME,
  CHROME_ARGS,
  feedFor,
  feedUntil,
  flatReadings,
  haveChrome,
  headingData,
  near,
  openApp,
  type SensorType,
} from '../helpers/browser-harness';
import { launchOnApp, BERLIN } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the app in Chromium: when it cannot show a heading', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  describe('no heading, and why', () => {
    it('no sensors at all: "no compass sensor", and never a needle', async () => {
      const { context, page } = await open([]);
      await expect.poll(async () => (await headingData(page)).status, { timeout: 15_000 }).toMatch(/No compass sensor on this device/);
      const d = await headingData(page);
      expect(d.source).toBe('none');
      expect(d.trueHeading).toBe('');
      expect(d.digits).toBe('---');
      expect(d.badge).toBe('No compass sensor');
      await context.close();
    }, 60_000);

    it('permission withdrawn while running: the heading goes, and the page says what to do', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      await context.clearPermissions();
      await context.grantPermissions(['geolocation']);
      await feedFor(page, cdp, flatReadings(30), 2000);
      const d = await headingData(page);
      expect(d.digits).toBe('---');
      expect(d.source).toBe('none');
      expect(d.status).toMatch(/refused.*Allow motion sensors/);
      expect(d.badge).toBe('Sensors not allowed');
      await context.close();
    }, 60_000);

    it('hidden and shown again: a recording is flushed to storage when hidden; no "stopped" while hidden; the compass resumes', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      await page.click('#record');
      await page.click('#record-go');
      await feedFor(page, cdp, flatReadings(30), 500);
      const setVisibility = (state: 'hidden' | 'visible') =>
        page.evaluate((v) => {
          Object.defineProperty(document, 'visibilityState', { get: () => v, configurable: true });
          document.dispatchEvent(new Event('visibilitychange'));
        }, state);
      await setVisibility('hidden');
      const chunks = async () =>
        page.evaluate(
          () =>
            new Promise<number>((resolve) => {
              const req = indexedDB.open('keyval-store');
              req.onsuccess = () => {
                const keys = req.result.transaction('keyval').objectStore('keyval').getAllKeys();
                keys.onsuccess = () => resolve((keys.result as string[]).filter((k) => /^rec\..*\.magnetometer\.\d+$/.test(String(k))).length);
              };
            }),
        );
      await expect.poll(chunks).toBeGreaterThan(0);
      // Hidden pages get no readings: that is not a failure.
      await page.waitForTimeout(3500);
      expect((await headingData(page)).status).not.toMatch(/stopped/);
      await setVisibility('visible');
      await feedUntil(page, cdp, flatReadings(80), near('magneticHeading', 80, 1));
      await context.close();
    }, 60_000);

    it('motion sensors refused: says so and how to allow them', async () => {
      const { context, page } = await open(['magnetometer', 'accelerometer', 'absolute-orientation'], { permissions: ['geolocation'] });
      await expect.poll(async () => (await headingData(page)).status, { timeout: 15_000 }).toMatch(/refused.*Allow motion sensors/);
      expect((await headingData(page)).source).toBe('none');
      await context.close();
    }, 60_000);

    it('a Permissions-Policy that blocks the sensors: says so', async () => {
      const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { ...BERLIN, accuracy: 10 } });
      await context.route('**/*', async (route) => {
        const response = await route.fetch();
        const headers = { ...response.headers() };
        if (route.request().resourceType() === 'document') headers['permissions-policy'] = 'magnetometer=(), accelerometer=(), gyroscope=()';
        await route.fulfill({ response, headers });
      });
      const { page } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer', 'absolute-orientation'] });
      await expect.poll(async () => (await headingData(page)).status, { timeout: 15_000 }).toMatch(/Permissions-Policy/);
      expect((await headingData(page)).source).toBe('none');
      await context.close();
    }, 60_000);

    it('a sensor that stops: the heading goes blank and the page says so', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
      // No more readings: within a few seconds the stale heading must not be shown.
      await expect.poll(async () => (await headingData(page)).digits, { timeout: 10_000 }).toBe('---');
      expect((await headingData(page)).status).toMatch(/stopped/);
      // Readings again: the compass comes back by itself.
      await feedUntil(page, cdp, flatReadings(90), near('magneticHeading', 90, 0.5), 20_000);
      await context.close();
    }, 60_000);
  });

  it('an insecure connection: says to use https, and shows no heading', async () => {
    const port = new URL(url).port;
    const insecure = await chromium.launch({ executablePath: CHROME, args: [...CHROME_ARGS, '--host-resolver-rules=MAP compass.test 127.0.0.1'] });
    try {
      const context = await insecure.newContext({ permissions: ALL_PERMISSIONS });
      const page = await context.newPage();
      await page.goto(`http://compass.test:${port}/`);
      expect(await page.evaluate(() => isSecureContext)).toBe(false);
      await expect.poll(async () => (await headingData(page)).status).toMatch(/secure connection.*https/);
      expect((await headingData(page)).source).toBe('none');
    } finally {
      await insecure.close();
    }
  }, 60_000);

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
