/**
 * The built app in headless Chromium (Debian's chromium + playwright-core), with virtual
 * sensors over CDP (../shared/research/browser.md): what a user sees.
 * Skipped where no Chromium is installed, except in CI, where it is required.
 */
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { build, preview, type PreviewServer } from 'vite';
import { chromium, type Browser } from 'playwright-core';

const CHROME = process.env.CHROME_BIN ?? '/usr/bin/chromium';
const haveChrome = existsSync(CHROME);
if (process.env.CI && !haveChrome) throw new Error(`CI needs Chromium at ${CHROME} for the end-to-end tests (.ci/run installs it)`);

const ROOT = fileURLToPath(new URL('../../', import.meta.url));
const ARGS = ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic', '--enable-features=GenericSensorExtraClasses'];

describe.skipIf(!haveChrome)('the app in Chromium', () => {
  let server: PreviewServer;
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    process.env.COMPASS_HTTP = '1'; // localhost is a secure context already
    await build({ root: ROOT, logLevel: 'error', build: { outDir: 'dist-e2e', emptyOutDir: true } });
    server = await preview({ root: ROOT, logLevel: 'error', build: { outDir: 'dist-e2e' }, preview: { port: 0, host: '127.0.0.1' } });
    url = server.resolvedUrls!.local[0];
    browser = await chromium.launch({ executablePath: CHROME, args: ARGS });
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  async function open(opts: { sensors: boolean; permissions?: string[] }) {
    const context = await browser.newContext({
      permissions: opts.permissions ?? ['accelerometer', 'gyroscope', 'magnetometer', 'geolocation'],
      geolocation: { latitude: 52.52, longitude: 13.405, accuracy: 10 },
    });
    const page = await context.newPage();
    const cdp = await context.newCDPSession(page);
    if (opts.sensors) for (const type of ['magnetometer', 'accelerometer'] as const) await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: true, type });
    await page.goto(url);
    return { context, page, cdp };
  }

  it('flat, top edge at 45° magnetic in Berlin: shows 45° magnetic and the true heading with the WMM declination', async () => {
    const { context, page, cdp } = await open({ sensors: true });
    const h = (45 * Math.PI) / 180;
    for (let i = 0; i < 25; i++) {
      await cdp.send('Emulation.setSensorOverrideReadings', { type: 'accelerometer', reading: { xyz: { x: 0, y: 0, z: 9.81 } } });
      await cdp.send('Emulation.setSensorOverrideReadings', { type: 'magnetometer', reading: { xyz: { x: -20 * Math.sin(h), y: 20 * Math.cos(h), z: -45 } } });
      await page.waitForTimeout(110);
    }
    const d = await page.evaluate(() => ({ ...(document.querySelector('#heading') as HTMLElement).dataset }));
    expect(d.source).toBe('magnetometer');
    expect(Number(d.magneticHeading)).toBeCloseTo(45, 0);
    // WMM2025 at Berlin today is about +5°; the page must add it, east positive.
    const decl = Number(d.declination);
    expect(decl).toBeGreaterThan(4);
    expect(decl).toBeLessThan(7);
    expect(Number(d.trueHeading)).toBeCloseTo(45 + decl, 0);
    await expect.poll(() => page.textContent('#heading-cardinal')).toBe('NE');
    await context.close();
  }, 60_000);

  it('without sensors it says so and shows no needle', async () => {
    const { context, page } = await open({ sensors: false });
    // The page retries a failed start once before it reports.
    await expect.poll(() => page.textContent('#status'), { timeout: 10_000 }).toMatch(/could not be started|No compass sensor/);
    const d = await page.evaluate(() => ({ ...(document.querySelector('#heading') as HTMLElement).dataset }));
    expect(d.source).toBe('none');
    expect(d.trueHeading).toBe('');
    await context.close();
  }, 60_000);
});
