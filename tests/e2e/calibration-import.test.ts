/**
 * The page's calibration Import and stored record against unsound soft iron (issue #20, item 2),
 * in the built app in headless Chromium with virtual sensors. Skipped where no Chromium is
 * installed, except in CI, where it is required.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { feedUntil, flatReadings, haveChrome, headingData, near, openApp } from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';

/** The page's stored calibration record (idb-keyval's default store), read or replaced. */
const storedRecord = (page: Page) =>
  page.evaluate(
    () =>
      new Promise<Record<string, unknown>>((resolve, reject) => {
        const req = indexedDB.open('keyval-store');
        req.onsuccess = () => {
          const get = req.result.transaction('keyval').objectStore('keyval').get('calibration.v1');
          get.onsuccess = () => resolve(get.result);
          get.onerror = () => reject(get.error);
        };
        req.onerror = () => reject(req.error);
      }),
  );
const storeRecord = (page: Page, record: Record<string, unknown>) =>
  page.evaluate(
    (rec) =>
      new Promise<void>((resolve, reject) => {
        const req = indexedDB.open('keyval-store');
        req.onsuccess = () => {
          const tx = req.result.transaction('keyval', 'readwrite');
          tx.objectStore('keyval').put(rec, 'calibration.v1');
          tx.oncomplete = () => resolve();
          tx.onerror = () => reject(tx.error);
        };
        req.onerror = () => reject(req.error);
      }),
    record,
  );

describe.skipIf(!haveChrome)('calibration import and storage in Chromium', () => {
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
  });

  it('Import refuses a singular soft iron with the reason and the heading stays the uncalibrated truth; a stored one is refused on load, and one without a device too', async () => {
    const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'] });
    // The phone lies flat with its top to magnetic 210° (issue #20: the file's calibration showed 81° there).
    await feedUntil(page, cdp, flatReadings(210), near('magneticHeading', 210, 1));
    await page.click('#open-calibration');
    const chooser = async (name: string, text: string) => {
      const [fc] = await Promise.all([page.waitForEvent('filechooser'), page.click('#calibration-import-button')]);
      await fc.setFiles({ name, mimeType: 'application/json', buffer: Buffer.from(text) });
    };
    const sound = {
      solver: '10',
      offset: [0, 0, 0],
      softIron: [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
      fieldStrength: 49.5,
      fitErrorPercent: 1,
      samplesUsed: 200,
      coverage: 0.8,
    };
    await chooser(
      'singular.json',
      JSON.stringify({
        ...sound,
        softIron: [
          [1, 1, 0],
          [1, 1, 0],
          [0, 0, 1],
        ],
      }),
    );
    await expect.poll(() => page.textContent('#calibration-error')).toMatch(/^singular\.json: softIron must be positive definite/);
    await chooser(
      'swapped.json',
      JSON.stringify({
        ...sound,
        softIron: [
          [0, 1, 0],
          [1, 0, 0],
          [0, 0, 1],
        ],
      }),
    );
    await expect.poll(() => page.textContent('#calibration-error')).toMatch(/^swapped\.json: softIron must be positive definite/);
    await page.keyboard.press('Escape');
    expect((await headingData(page)).status).not.toMatch(/Imported/);
    // Nothing was stored, and the heading is still the truth.
    expect(await storedRecord(page)).toBeUndefined();
    await feedUntil(page, cdp, flatReadings(210), near('magneticHeading', 210, 1));

    // A sound file is taken and stored (with this device's key); then the stored record is damaged in two ways.
    await page.click('#open-calibration');
    await chooser('sound.json', JSON.stringify(sound));
    await expect.poll(async () => (await headingData(page)).status).toMatch(/Imported the calibration from sound\.json/);
    await page.keyboard.press('Escape');
    await expect.poll(() => storedRecord(page)).toMatchObject({ format: 'compass-calibration', device: expect.any(String) });
    const record = await storedRecord(page);

    await storeRecord(page, {
      ...record,
      softIron: [
        [1, 1, 0],
        [1, 1, 0],
        [0, 0, 1],
      ],
    });
    await page.reload();
    await expect.poll(async () => (await headingData(page)).status).toMatch(/The stored calibration: softIron must be positive definite.*ignored/);
    await feedUntil(page, cdp, flatReadings(210), near('magneticHeading', 210, 1));

    const { device: _device, ...withoutDevice } = record;
    void _device;
    await storeRecord(page, withoutDevice);
    await page.reload();
    await expect.poll(async () => (await headingData(page)).status).toMatch(/The stored calibration does not say which device it was made on.*ignored/);
    await context.close();
  }, 120_000);
});
