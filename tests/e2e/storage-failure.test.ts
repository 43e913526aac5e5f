/**
 * The recorder in the built app when storage fails as a full disk does: IndexedDB takes the put,
 * then its transaction aborts with QuotaExceededError, for as long as the disk is full (an init
 * script wraps IDBObjectStore.prototype.put; `__diskFull` says when). The truth is the readings
 * the test pushed: the saved file must hold them without a gap, and a recording cut by a reload
 * must say what it holds and what never reached storage.
 */
import { readFileSync } from 'node:fs';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { readTrace } from '../../src/core/trace';
import { feedFor, feedUntil, flatReadings, haveChrome, headingData, near, openApp } from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';

/** A disk that fills: while `__diskFull`, every put is accepted and its transaction then aborts with QuotaExceededError. */
function diskThatFills(): void {
  const put = IDBObjectStore.prototype.put;
  IDBObjectStore.prototype.put = function (this: IDBObjectStore, ...args: Parameters<IDBObjectStore['put']>) {
    const req = put.apply(this, args);
    if ((globalThis as { __diskFull?: boolean }).__diskFull) {
      const tx = this.transaction;
      Object.defineProperty(tx, 'error', { get: () => new DOMException('The quota has been exceeded.', 'QuotaExceededError'), configurable: true });
      tx.abort();
    }
    return req;
  };
}

const setDiskFull = (page: Page, full: boolean) =>
  page.evaluate((f) => {
    (globalThis as { __diskFull?: boolean }).__diskFull = f;
  }, full);

/** Writes records straight into the app's IndexedDB store (idb-keyval's). */
const putRecords = (page: Page, records: Array<[string, unknown]>) =>
  page.evaluate(
    (recs) =>
      new Promise<void>((resolve, reject) => {
        const req = indexedDB.open('keyval-store');
        req.onupgradeneeded = () => req.result.createObjectStore('keyval');
        req.onsuccess = () => {
          const tx = req.result.transaction('keyval', 'readwrite');
          for (const [k, v] of recs) tx.objectStore('keyval').put(v, k);
          tx.oncomplete = () => resolve();
          tx.onerror = () => reject(tx.error);
        };
        req.onerror = () => reject(req.error);
      }),
    records,
  );

async function savedTrace(page: Page) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#record-save')]);
  const text = readFileSync(await download.path(), 'utf8');
  return readTrace(JSON.parse(text), 'saved from the page');
}

/** The magnetometer rows' times, ms from the start of the recording. */
const times = (values: Float64Array) => values.filter((_, k) => k % 4 === 0);
const largestGap = (t: Float64Array) => t.reduce((g, v, i) => (i === 0 ? 0 : Math.max(g, v - t[i - 1])), 0);

describe.skipIf(!haveChrome)('a recording when storage is full (Chromium)', () => {
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
  });

  const open = () => openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'], init: diskThatFills });

  it('full for 9 s of a 20 s recording: said while recording, nothing lost once storage frees, the saved file has no gap', async () => {
    const { context, page, cdp } = await open();
    await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
    await page.click('#record');
    await page.click('#record-go');
    await expect.poll(() => page.getAttribute('#record', 'data-recording')).toBe('true');
    await feedFor(page, cdp, flatReadings(30), 4000);
    await setDiskFull(page, true);
    const full = Date.now();
    const said = await feedUntil(page, cdp, flatReadings(31), (d) =>
      /Storage full: \d+ s not yet saved, keeping them in memory and trying again/.test(d.status),
    );
    console.log(`while full: ${said.status}`);
    await feedFor(page, cdp, flatReadings(32), 9000 - (Date.now() - full));
    const late = Number(/Storage full: (\d+) s not yet saved/.exec((await headingData(page)).status)?.[1]);
    expect(late).toBeGreaterThanOrEqual(7);
    // The counter goes on counting meanwhile: the recording is not stopped.
    expect(await page.textContent('#record')).toMatch(/Stop · 0:1\d/);
    await setDiskFull(page, false);
    await feedUntil(page, cdp, flatReadings(33), (d) => /Storage works again: the recording is saved, nothing was lost/.test(d.status), 10_000);
    await feedFor(page, cdp, flatReadings(34), 5000);
    await page.click('#record');
    await expect.poll(() => page.isVisible('#record-done')).toBe(true);
    const summary = await page.textContent('#record-summary');
    expect(summary).toMatch(/^It holds 0:(19|2\d) of readings \(rows: .*magnetometer \d+/);
    expect(summary).not.toMatch(/Left out|only in memory|lost/);
    const t = times((await savedTrace(page)).magnetometer.values);
    // 10 Hz for about 20 s, and no second missing: the readings from the full disk's 9 s are there.
    expect(t[t.length - 1] - t[0]).toBeGreaterThan(18_000);
    expect(largestGap(t)).toBeLessThan(1000);
    await context.close();
  }, 90_000);

  it('the page reloaded while storage was full: the recording is offered with what reached storage, and says what was lost', async () => {
    const { context, page, cdp } = await open();
    await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
    await page.click('#record');
    await page.click('#record-go');
    await feedFor(page, cdp, flatReadings(30), 3000);
    await setDiskFull(page, true);
    const full = await feedUntil(page, cdp, flatReadings(30), (d) => /Storage full: [4-9] s not yet saved/.test(d.status));
    const unsavedS = Number(/Storage full: (\d+) s/.exec(full.status)![1]);
    // The page goes away with storage still full (after the reload it is free again).
    await page.reload();
    await expect.poll(() => page.isVisible('#record-done'), { timeout: 10_000 }).toBe(true);
    const summary = await page.textContent('#record-summary');
    console.log(`offered after the reload: ${summary}`);
    expect(summary).toMatch(/^A recording was left unfinished; here is what was saved\. It holds 0:0[234] of readings \(rows: .*magnetometer \d+/);
    // The span said lost is at least what the page said was waiting before it went, and starts where what was saved ends.
    const lost = /It was not stopped, and 0:(\d\d)–0:(\d\d) never reached storage \(it was full\), so that part is lost\./.exec(summary ?? '');
    expect(lost).not.toBeNull();
    const [fromS, toS] = [Number(lost![1]), Number(lost![2])];
    expect(toS - fromS).toBeGreaterThanOrEqual(unsavedS - 1);
    expect(Math.abs(fromS - Number(/It holds 0:(\d\d)/.exec(summary ?? '')![1]))).toBeLessThanOrEqual(1);
    // The saved seconds' readings are in the file: a few a second at least, however slowly a loaded machine feeds them.
    const t = times((await savedTrace(page)).magnetometer.values);
    expect(t.length).toBeGreaterThan(3 * Number(/It holds 0:(\d\d)/.exec(summary ?? '')![1]));
    await context.close();
  }, 90_000);

  it('a damaged recording in storage (a garbage chunk, a chunk count of 1e9): offered at once as valid JSON, the damage said', async () => {
    const { context, page } = await open();
    await putRecords(page, [
      ['rec.current', 'x1'],
      ['rec.x1.header', { id: 'x1', startedAtIso: '2026-12-12T10:00:00.000Z', t0Ms: 0, keepPosition: false, device: 'd', userAgent: 'u', location: null }],
      ['rec.x1.counts', { magnetometer: 1e9, accelerometer: 1e9 }],
      ['rec.x1.magnetometer.0', 'garbage'],
      ['rec.x1.magnetometer.1', '[100,-2.4,9.2,-51.5],[200,-2.4,9.3,-51.5]'],
      ['rec.x1.accelerometer.0', '[100,0.4,1.1,9.76]'],
    ]);
    await page.reload();
    await expect.poll(() => page.isVisible('#record-done'), { timeout: 10_000 }).toBe(true);
    const summary = await page.textContent('#record-summary');
    expect(summary).toMatch(/It holds 0:00 of readings \(rows: magnetometer 2, accelerometer 1\)/);
    expect(summary).toMatch(/Left out: 1 damaged piece of the magnetometer readings\./);
    const trace = await savedTrace(page);
    expect(trace.magnetometer.rows).toBe(2);
    await context.close();
  }, 60_000);
});
