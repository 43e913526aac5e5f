/**
 * The built app in headless Chromium with virtual sensors: calibration, guided by tumbling the
 * phone, imported from a file, kept in storage (or not, when it is full), and reset.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Browser } from 'playwright-core';
import {
  feedUntil,
  flatReadings,
  haveChrome,
  headingData,
  type HeadingData,
  headingError,
  near,
  openApp,
  push,
  type SensorType,
  tumbleReadings,
} from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';

describe.skipIf(!haveChrome)('the app in Chromium: calibration', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  describe('calibration', () => {
    it('guided: the rings fill as the phone tumbles, a fit is found, stored, and used on the next start; reset forgets it', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const offset: [number, number, number] = [35, -20, 60];
      // The phone's own hard iron is there from the start: uncalibrated, the field it reads is
      // nothing like the Earth's here, so there is no heading, and the page says why and what to do.
      const before = await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [offset[0], 19 + offset[1], -46 + offset[2]] }, (x) =>
        /^No heading: the field/.test(x.warnings),
      );
      expect(before.digits).toBe('---');
      expect(before.warnings).toMatch(/calibrate/);
      await page.click('#open-calibration');
      expect(await page.isVisible('#calibration')).toBe(true);
      // Turn until the screen says the calibration is good, as a user would (at most four rounds;
      // one or two on an idle machine), each round through orientations a little apart from the
      // last one's, as a hand's would be.
      const n = 110;
      for (let round = 0; round < 4; round++) {
        for (let i = 0; i < n; i++) {
          await push(cdp, tumbleReadings(((i + round * 37) % n) + round / 4, n, offset));
          await page.waitForTimeout(115);
        }
        if (/Calibration good/.test((await page.textContent('#calibration-result')) ?? '')) break;
      }
      await expect.poll(async () => page.textContent('#calibration-result'), { timeout: 10_000 }).toMatch(/Calibration good/);
      const lit = await page.locator('#coverage .cell.some, #coverage .cell.full').count();
      expect(lit).toBeGreaterThan(30);
      expect(Number(await page.getAttribute('#calibration-progress', 'data-coverage'))).toBeGreaterThan(0.3);
      await page.keyboard.press('Escape');
      // With the offset removed the flat phone reads true again.
      const d = await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [offset[0], 19 + offset[1], -46 + offset[2]] }, near('magneticHeading', 0, 1));
      expect(d.details).toMatch(/calibration (good|provisional)/);
      // Stored: the next start says so and uses it from the first heading drawn (uncalibrated,
      // this phone would read 268°), with no false alarm while it arrives.
      await page.reload();
      const seen: HeadingData[] = [];
      // Two seconds of readings, and more until six headings have been drawn (a loaded machine
      // draws fewer): every one of them is looked at.
      for (const until = Date.now() + 2000, atMost = Date.now() + 20_000; (Date.now() < until || seen.length <= 5) && Date.now() < atMost; ) {
        await push(cdp, { acc: [0, 0, 9.81], mag: [offset[0], 19 + offset[1], -46 + offset[2]] });
        await page.waitForTimeout(50);
        const x = await headingData(page);
        if (x.magneticHeading !== '') seen.push(x);
      }
      expect(seen.length).toBeGreaterThan(5);
      for (const x of seen) {
        expect(headingError(Number(x.magneticHeading), 0)).toBeLessThan(2);
        expect(x.warnings).not.toMatch(/interference/i);
      }
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Using the calibration from \d{4}-\d\d-\d\d/);
      const east = await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [offset[0] - 19, offset[1], -46 + offset[2]] }, near('magneticHeading', 90, 1)); // north to the left: the top points east
      // The calibration was in place before the first reading: no step in the field, no false alarm.
      expect(east.warnings).not.toMatch(/interference/i);
      // Reset: forgotten, here and in storage.
      await page.click('#open-calibration');
      await page.click('#calibration-reset');
      await page.click('#calibration-reset-confirm');
      await page.keyboard.press('Escape');
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Calibration reset/);
      await page.reload();
      await feedUntil(page, cdp, flatReadings(0), near('magneticHeading', 0, 1));
      expect((await headingData(page)).status).not.toMatch(/Using the calibration/);
      await context.close();
    }, 120_000);

    it('storage full: the calibration is used anyway, and the page says it could not be saved', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer'], {
        init: () => {
          IDBObjectStore.prototype.put = function () {
            throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
          };
        },
      });
      await feedUntil(page, cdp, flatReadings(0), near('magneticHeading', 0, 1));
      await page.click('#open-calibration');
      const [fc] = await Promise.all([page.waitForEvent('filechooser'), page.click('#calibration-import-button')]);
      await fc.setFiles({
        name: 'cal.json',
        mimeType: 'application/json',
        buffer: Buffer.from(
          JSON.stringify({
            solver: '4',
            offset: [10, 0, 0],
            softIron: [
              [1, 0, 0],
              [0, 1, 0],
              [0, 0, 1],
            ],
            fieldStrength: 49.8,
            fitErrorPercent: 1.1,
          }),
        ),
      });
      await expect.poll(async () => (await headingData(page)).status).toMatch(/could not be saved on this phone \(storage full or blocked\)/);
      await page.keyboard.press('Escape');
      await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [10, 19, -46] }, near('magneticHeading', 0, 0.5));
      await context.close();
    }, 60_000);

    it('import: a good file is used, a bad one is refused with the reason; a damaged stored record is ignored with a message', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(0), near('magneticHeading', 0, 1));
      await page.click('#open-calibration');
      const good = {
        solver: '4',
        offset: [10, 0, 0],
        softIron: [
          [1, 0, 0],
          [0, 1, 0],
          [0, 0, 1],
        ],
        fieldStrength: 49.8,
        fitErrorPercent: 1.1,
        samplesUsed: 200,
        coverage: 0.8,
      };
      const chooser = async (name: string, text: string) => {
        const [fc] = await Promise.all([page.waitForEvent('filechooser'), page.click('#calibration-import-button')]);
        await fc.setFiles({ name, mimeType: 'application/json', buffer: Buffer.from(text) });
      };
      await chooser(
        'bad.json',
        JSON.stringify({
          ...good,
          softIron: [
            [1, 2, 0],
            [0, 1, 0],
            [0, 0, 1],
          ],
        }),
      );
      await expect.poll(() => page.textContent('#calibration-error')).toMatch(/bad\.json: softIron must be symmetric/);
      await chooser('huge.json', ' '.repeat(100_000));
      await expect.poll(() => page.textContent('#calibration-error')).toMatch(/too large/);
      await chooser('good.json', JSON.stringify(good));
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Imported the calibration from good\.json/);
      await page.keyboard.press('Escape');
      // The 10 µT x offset is now taken off: raw (10, 19, −46) reads north.
      await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [10, 19, -46] }, near('magneticHeading', 0, 0.5));
      // A damaged record in IndexedDB: ignored, with a message.
      await page.evaluate(
        () =>
          new Promise<void>((resolve, reject) => {
            const req = indexedDB.open('keyval-store');
            req.onsuccess = () => {
              const tx = req.result.transaction('keyval', 'readwrite');
              tx.objectStore('keyval').put({ format: 'compass-calibration', version: 1, solver: '10', offset: 'garbage' }, 'calibration.v1');
              tx.oncomplete = () => resolve();
              tx.onerror = () => reject(tx.error);
            };
            req.onerror = () => reject(req.error);
          }),
      );
      await page.reload();
      await expect.poll(async () => (await headingData(page)).status).toMatch(/stored calibration: offset must be a list of 3 numbers.*ignored/);
      await context.close();
    }, 90_000);
  });

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
