/**
 * The built app in headless Chromium with virtual sensors: using it (the bearing lock, the
 * screen kept on, what a screen reader hears, the worker crashing and hanging), the recorder
 * and the diagnostics.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { readFileSync } from 'node:fs';
import { readTrace } from '../../src/core/trace';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Browser } from 'playwright-core';
import { feedFor, feedUntil, flatReadings, haveChrome, headingError, near, openApp, push, type SensorType } from '../helpers/browser-harness';
import { launchOnApp, BERLIN, declinationAt, model } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the app in Chromium: using it', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  describe('using it', () => {
    it('bearing lock: keep a bearing, turn, and see how far off it is', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const decl = declinationAt(BERLIN.latitude, BERLIN.longitude);
      await feedUntil(page, cdp, flatReadings(60), near('magneticHeading', 60, 0.3));
      await page.click('#lock');
      expect(await page.getAttribute('#lock', 'aria-pressed')).toBe('true');
      const locked = Number(await page.getAttribute('#bearing', 'data-bearing'));
      expect(headingError(locked, 60 + decl)).toBeLessThan(0.5);
      // Turn 25° left: the locked bearing is now 25° to the right.
      await feedUntil(page, cdp, flatReadings(35), near('magneticHeading', 35, 0.3));
      await expect.poll(async () => Number(await page.getAttribute('#bearing', 'data-off-by'))).toBeCloseTo(25, 0);
      expect(await page.textContent('#bearing')).toMatch(/turn 25° right/);
      await page.click('#lock');
      expect(await page.isVisible('#bearing')).toBe(false);
      await context.close();
    }, 60_000);

    it('keeps the screen on while visible', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedFor(page, cdp, flatReadings(0), 300);
      await expect.poll(() => page.evaluate(() => document.body.dataset.wakeLock)).toBe('on');
      await context.close();
    }, 60_000);

    it('accessible: named controls, a calm aria-live reading, no live region on the digits', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(90), (x) => near('magneticHeading', 90, 0.5)(x) && /degrees, [NESW]+, true north/.test(x.spoken), 10_000);
      // The spoken reading changes at most every 3 s, however fast the heading does: turn the phone
      // for 8 s and time every change of the live region.
      await page.evaluate(() => {
        const w = window as unknown as { spokenAt: number[] };
        w.spokenAt = [];
        new MutationObserver(() => w.spokenAt.push(performance.now())).observe(document.getElementById('spoken')!, {
          childList: true,
          characterData: true,
          subtree: true,
        });
      });
      for (let k = 0; k < 72; k++) {
        await push(cdp, flatReadings(90 + 4 * k));
        await page.waitForTimeout(110);
      }
      const at = await page.evaluate(() => (window as unknown as { spokenAt: number[] }).spokenAt);
      const gaps = at.slice(1).map((t, i) => t - at[i]);
      console.log(`spoken ${at.length} times in 8 s of turning; shortest gap ${gaps.length ? Math.min(...gaps).toFixed(0) : '—'} ms`);
      expect(at.length).toBeGreaterThanOrEqual(2);
      expect(Math.min(...gaps)).toBeGreaterThanOrEqual(2900);
      expect(await page.getAttribute('#rose', 'role')).toBe('img');
      expect(await page.getAttribute('#rose', 'aria-label')).toMatch(/Compass rose/);
      expect(await page.getAttribute('#open-settings', 'aria-label')).toMatch(/settings/i);
      expect(await page.getAttribute('#heading', 'aria-live')).toBeNull();
      await context.close();
    }, 60_000);

    it('the worker crashes, then hangs: it is replaced each time and the position is kept', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer'], { path: '?metrics' });
      const decl = declinationAt(BERLIN.latitude, BERLIN.longitude);
      await feedUntil(page, cdp, flatReadings(45), (x) => near('magneticHeading', 45, 0.5)(x) && x.declination !== '');
      const restarts = () => page.evaluate(() => (globalThis as unknown as { __compassMetrics: { workerRestarts: number } }).__compassMetrics.workerRestarts);
      expect(await restarts()).toBe(0);
      // An uncaught error inside the worker.
      await page.workers()[0].evaluate(() => {
        setTimeout(() => {
          throw new Error('injected crash');
        });
      });
      await feedUntil(page, cdp, flatReadings(50), near('magneticHeading', 50, 0.5));
      expect(await restarts()).toBe(1);
      // A worker that stops answering.
      await expect.poll(() => page.workers().length).toBe(1);
      await page.workers()[0].evaluate(() => {
        setTimeout(() => {
          for (;;) {
            /* hang */
          }
        });
      });
      const d = await feedUntil(page, cdp, flatReadings(55), (x) => near('magneticHeading', 55, 0.5)(x), 15_000);
      expect(await restarts()).toBe(2);
      // No new fix came in: the position was handed to the new workers by the page.
      expect(Number(d.declination)).toBeCloseTo(decl, 1);
      expect(headingError(Number(d.trueHeading), 55 + decl)).toBeLessThan(0.5);
      await context.close();
    }, 60_000);
  });

  describe('recorder and diagnostics', () => {
    it('records the raw streams into a v1 trace that the project reads, without the position unless asked; diagnostics show the field', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      await page.click('#open-diagnostics');
      // The virtual field is 19 µT horizontal and 46 µT down: |B| 49.8 µT, dip 67.6°; expected: the WMM's at Berlin.
      const expected = model.fieldAt(BERLIN.latitude, BERLIN.longitude, 0, Date.now()).totalIntensityUt.toFixed(1);
      // (The harness adds a real sensor's ±0.03 µT of noise, so the last digit may move.)
      await expect
        .poll(() => page.textContent('#diagnostics-summary'))
        .toMatch(new RegExp(`^\\|B\\| 49\\.[789] µT \\(expected ${expected.replace('.', '\\.')}\\) · dip 67\\.[4-8]°$`));
      await page.keyboard.press('Escape');
      await page.click('#record');
      expect(await page.isChecked('#record-position')).toBe(false);
      await page.click('#record-go');
      await expect.poll(() => page.getAttribute('#record', 'data-recording')).toBe('true');
      for (let i = 0; i < 20; i++) {
        await push(cdp, flatReadings(30 + i));
        await page.waitForTimeout(110);
      }
      await expect.poll(() => page.textContent('#record')).toMatch(/Stop · 0:0\d · 0\.\d\d MB/);
      await page.click('#record');
      await expect.poll(() => page.isVisible('#record-done')).toBe(true);
      expect(await page.textContent('#record-summary')).toMatch(/without your position/);
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#record-save')]);
      expect(download.suggestedFilename()).toMatch(/^compass-.*\.trace\.json$/);
      const text = readFileSync(await download.path(), 'utf8');
      const trace = readTrace(JSON.parse(text), 'recorded in the browser');
      expect(trace.magnetometer.rows).toBeGreaterThan(10);
      expect(trace.accelerometer.rows).toBeGreaterThan(10);
      expect(trace.geolocation).toBeNull();
      expect(trace.meta.source).toBe('recorded in the app');
      await context.close();
    }, 60_000);
  });

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
