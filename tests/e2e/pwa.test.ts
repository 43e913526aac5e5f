/**
 * The built app in headless Chromium: installable, offline after one visit, a new version taken
 * only when the user taps, and the security headers with nothing leaving the origin.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Browser, chromium } from 'playwright-core';
import { serveApp } from '../helpers/app-server';
import { ALL_PERMISSIONS, CHROME, CHROME_ARGS, feedUntil, flatReadings, haveChrome, near, openApp, type SensorType } from '../helpers/browser-harness';
import { launchOnApp, BERLIN, CAPE_TOWN, CAPE_TOWN_FIELD, declinationAt } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the app in Chromium: the PWA and its security', () => {
  let browser: Browser;
  let url: string;
  let appDir: string;
  beforeAll(async () => {
    ({ browser, url, dir: appDir } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  describe('the PWA', () => {
    it('is installable (Page.getInstallabilityErrors is empty) and works offline after one visit', async () => {
      const dir = mkdtempSync(join(tmpdir(), 'compass-profile-'));
      const context = await chromium.launchPersistentContext(dir, {
        executablePath: CHROME,
        args: CHROME_ARGS,
        permissions: ALL_PERMISSIONS,
        geolocation: { ...CAPE_TOWN, accuracy: 10 },
      });
      try {
        const { page, cdp } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer'] });
        const manifest = await cdp.send('Page.getAppManifest');
        expect(manifest.errors).toEqual([]);
        await expect.poll(async () => (await cdp.send('Page.getInstallabilityErrors')).installabilityErrors, { timeout: 15_000 }).toEqual([]);
        const parsed = JSON.parse(manifest.data ?? '{}') as { display: string; icons: { sizes: string; purpose?: string }[] };
        expect(parsed.display).toBe('standalone');
        expect(parsed.icons.map((i) => `${i.sizes} ${i.purpose ?? 'any'}`)).toEqual(
          expect.arrayContaining(['192x192 any', '512x512 any', '192x192 maskable', '512x512 maskable']),
        );
        await feedUntil(page, cdp, flatReadings(0, CAPE_TOWN_FIELD), (x) => x.declination !== '');
        // The service worker has cached everything and controls the page.
        await page.evaluate(() => navigator.serviceWorker.ready);
        await expect.poll(() => page.evaluate(() => document.body.dataset.offlineReady), { timeout: 15_000 }).toBe('true');
        await page.reload();
        await expect.poll(() => page.evaluate(() => navigator.serviceWorker.controller !== null)).toBe(true);
        // Offline, with no location either: the app loads, the worker and the WMM load, and
        // the stored position still gives true north.
        await context.setOffline(true);
        await context.clearPermissions();
        await context.grantPermissions(['accelerometer', 'gyroscope', 'magnetometer']);
        await page.reload();
        const d = await feedUntil(page, cdp, flatReadings(30, CAPE_TOWN_FIELD), (x) => near('magneticHeading', 30, 0.5)(x) && x.trueHeading !== '');
        expect(Number(d.declination)).toBeCloseTo(declinationAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude), 1);
        await context.setOffline(false);
      } finally {
        await context.close();
        rmSync(dir, { recursive: true, force: true });
      }
    }, 90_000);
    it('a new version: the page offers "Reload", and only the user’s tap switches to it', async () => {
      const dir = mkdtempSync(join(tmpdir(), 'compass-profile-'));
      // A copy of the build, served apart: the new version is deployed into it, not into the
      // build the other files are testing at the same time.
      const site = mkdtempSync(join(tmpdir(), 'compass-site-'));
      cpSync(appDir, site, { recursive: true });
      const deployed = await serveApp(site);
      const swFile = join(site, 'sw.js');
      const original = readFileSync(swFile, 'utf8');
      const context = await chromium.launchPersistentContext(dir, {
        executablePath: CHROME,
        args: CHROME_ARGS,
        permissions: ALL_PERMISSIONS,
        geolocation: { ...BERLIN, accuracy: 10 },
      });
      try {
        const { page } = await openApp(context, deployed.url, {});
        await expect.poll(() => page.evaluate(() => document.body.dataset.offlineReady), { timeout: 15_000 }).toBe('true');
        const firstScript = await page.evaluate(
          () => navigator.serviceWorker.controller?.scriptURL ?? navigator.serviceWorker.ready.then((r) => r.active?.scriptURL),
        );
        expect(firstScript).toMatch(/sw\.js$/);
        // Deploy a new build (a changed service worker), and come back.
        writeFileSync(swFile, `${original}\n// next version\n`);
        await page.reload();
        await expect.poll(() => page.isVisible('#update'), { timeout: 15_000 }).toBe(true);
        const waiting = () => page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.waiting !== null);
        expect(await waiting()).toBe(true); // installed, but not in charge until the user says so
        await Promise.all([page.waitForEvent('load', { timeout: 15_000 }), page.click('#reload')]);
        await expect.poll(waiting).toBe(false);
      } finally {
        await context.close();
        await deployed.server.close();
        rmSync(dir, { recursive: true, force: true });
        rmSync(site, { recursive: true, force: true });
      }
    }, 90_000);
  });

  it('security: a strict CSP and a narrow Permissions-Policy, no violations and no request leaves the origin while it works', async () => {
    const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { ...BERLIN, accuracy: 10 } });
    const origins = new Set<string>();
    context.on('request', (r) => {
      origins.add(new URL(r.url()).origin);
    });
    await context.addInitScript(() => {
      (window as unknown as { violations: string[] }).violations = [];
      document.addEventListener('securitypolicyviolation', (e) =>
        (window as unknown as { violations: string[] }).violations.push(`${e.violatedDirective} ${e.blockedURI}`),
      );
    });
    const response = await context.request.get(url);
    // The camera only for the sun check's view (asked for when that button is tapped); never the microphone.
    expect(response.headers()['permissions-policy']).toMatch(/magnetometer=\(self\).*camera=\(self\), microphone=\(\)/);
    expect(response.headers()['content-security-policy']).toMatch(/default-src 'self'.*frame-ancestors 'none'/);
    const { page, cdp } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer'] });
    await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 1));
    // Use it: the dialogs, diagnostics, a lock, a recording.
    await page.click('#open-diagnostics');
    await page.waitForTimeout(300);
    await page.keyboard.press('Escape');
    await page.click('#open-calibration');
    await page.keyboard.press('Escape');
    await page.click('#lock');
    await page.click('#open-navigate');
    await page.keyboard.press('Escape');
    await page.click('#open-browser-info');
    await page.keyboard.press('Escape');
    const csp = await page.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
    expect(csp).toMatch(/script-src 'self'/);
    expect(await page.$$eval('script:not([src])', (s) => s.length)).toBe(0); // no inline scripts
    const allowed = await page.evaluate(
      () => (document as unknown as { featurePolicy?: { allowedFeatures(): string[] } }).featurePolicy?.allowedFeatures() ?? [],
    );
    expect(allowed).toEqual(expect.arrayContaining(['accelerometer', 'gyroscope', 'magnetometer', 'geolocation', 'screen-wake-lock']));
    expect(allowed).not.toContain('microphone');
    expect(await page.evaluate(() => (window as unknown as { violations: string[] }).violations)).toEqual([]);
    expect([...origins]).toEqual([new URL(url).origin]);
    await context.close();
  }, 60_000);

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
