/**
 * Sensors that stop and come back, in the built app (headless Chromium, virtual sensors): the
 * heading is blanked the moment the page says the sensor stopped, and a sensor that comes back
 * (its override switched off and on again, or readings that are null for seconds, as a failing
 * phone's are: an init script wraps the Magnetometer's getters where CDP cannot send null) is
 * used again rather than left at "No compass sensor".
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser } from 'playwright-core';
import { feedFor, feedUntil, flatQuaternion, flatReadings, haveChrome, headingData, type HeadingData, near, openApp, push } from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';

/** While `__magNull`, the Magnetometer reads null on every axis (its events still come). */
function magnetometerThatReadsNull(): void {
  const M = (window as unknown as { Magnetometer?: { prototype: object } }).Magnetometer;
  if (!M) return;
  for (const axis of ['x', 'y', 'z']) {
    const d = Object.getOwnPropertyDescriptor(M.prototype, axis);
    if (!d?.get) continue;
    const get = d.get;
    Object.defineProperty(M.prototype, axis, {
      configurable: true,
      get(this: object) {
        return (globalThis as { __magNull?: boolean }).__magNull ? null : get.call(this);
      },
    });
  }
}

/** While `__accNaN` (set from the start), the Accelerometer reads NaN on every axis: CDP cannot send it. */
function accelerometerThatReadsNaN(): void {
  (globalThis as { __accNaN?: boolean }).__accNaN = true;
  const A = (window as unknown as { Accelerometer?: { prototype: object } }).Accelerometer;
  if (!A) return;
  for (const axis of ['x', 'y', 'z']) {
    const d = Object.getOwnPropertyDescriptor(A.prototype, axis);
    if (!d?.get) continue;
    const get = d.get;
    Object.defineProperty(A.prototype, axis, {
      configurable: true,
      get(this: object) {
        return (globalThis as { __accNaN?: boolean }).__accNaN ? NaN : get.call(this);
      },
    });
  }
}

describe.skipIf(!haveChrome)('sensors that stop and come back (Chromium)', () => {
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
  });

  it('the magnetometer stops while the accelerometer goes on: the heading is blank whenever the page says "stopped", and is back with the readings', async () => {
    const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'] });
    await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
    // Only the accelerometer now: the worker still gets readings, and still sends states.
    const seen: HeadingData[] = [];
    const until = Date.now() + 6000;
    while (Date.now() < until) {
      await push(cdp, { acc: flatReadings(45).acc });
      await page.waitForTimeout(110);
      seen.push(await headingData(page));
    }
    const stopped = seen.filter((d) => /stopped sending readings/.test(d.status));
    expect(stopped.length).toBeGreaterThan(5);
    expect(stopped.filter((d) => d.digits !== '---').map((d) => `${d.digits} beside "${d.status}"`)).toEqual([]);
    expect(seen[seen.length - 1].digits).toBe('---');
    expect(seen[seen.length - 1].trueHeading).toBe('');
    await feedUntil(page, cdp, flatReadings(90), near('magneticHeading', 90, 0.5), 20_000);
    await context.close();
  }, 60_000);

  it('the magnetometer gone for 3 s (its sensor disconnected, then connected again): tried again, and used once it is back', async () => {
    const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'] });
    await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
    await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: false, type: 'magnetometer' });
    await feedFor(page, cdp, { acc: flatReadings(45).acc }, 3000);
    const gone = await headingData(page);
    console.log(`magnetometer gone: "${gone.status}", badge "${gone.badge}", digits ${gone.digits}`);
    expect(gone.digits).toBe('---');
    await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: true, type: 'magnetometer' });
    const back = Date.now();
    const d = await feedUntil(page, cdp, flatReadings(120), near('magneticHeading', 120, 0.5), 20_000);
    console.log(`heading back ${((Date.now() - back) / 1000).toFixed(1)} s after the sensor`);
    expect(d.source).toBe('magnetometer');
    expect(d.status).not.toMatch(/No compass sensor/);
    await context.close();
  }, 60_000);

  it('the magnetometer gone, and the orientation sensor taking over: once the magnetometer is back it replaces the platform heading', async () => {
    const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer', 'absolute-orientation'] });
    const both = (deg: number) => ({ ...flatReadings(deg), ...flatQuaternion(deg) });
    await feedUntil(page, cdp, both(45), (d) => d.source === 'magnetometer' && near('magneticHeading', 45, 0.5)(d));
    await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: false, type: 'magnetometer' });
    const other = await feedUntil(page, cdp, { acc: flatReadings(60).acc, quat: flatQuaternion(60).quat }, (d) => d.source === 'absolute-orientation', 20_000);
    console.log(`magnetometer gone: the page runs "${other.badge}"`);
    await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: true, type: 'magnetometer' });
    const back = Date.now();
    const d = await feedUntil(page, cdp, both(120), (x) => x.source === 'magnetometer' && near('magneticHeading', 120, 0.5)(x), 25_000);
    console.log(`magnetometer used again ${((Date.now() - back) / 1000).toFixed(1)} s after it came back: "${d.badge}"`);
    expect(d.badge).toMatch(/^Magnetometer \+ accelerometer/);
    await context.close();
  }, 90_000);

  it('null readings for 8 s: the page says the sensor stopped (never "no compass sensor on this device"), and uses it again once it reads', async () => {
    const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'], init: magnetometerThatReadsNull });
    await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
    // Long enough running that the silence is met by a restart at once (restarts are 10 s apart),
    // and the restart itself meets null readings.
    await feedFor(page, cdp, flatReadings(45), 8000);
    await page.evaluate(() => {
      (globalThis as { __magNull?: boolean }).__magNull = true;
    });
    const statuses = new Set<string>();
    const until = Date.now() + 8000;
    while (Date.now() < until) {
      await push(cdp, flatReadings(45));
      await page.waitForTimeout(110);
      const d = await headingData(page);
      statuses.add(d.status);
      if (/stopped|Trying again/.test(d.status)) expect(d.digits).toBe('---');
    }
    console.log(`while null: ${[...statuses].join(' | ')}`);
    expect([...statuses].some((s) => /stopped sending readings|stopped answering/.test(s))).toBe(true);
    expect([...statuses].filter((s) => /No compass sensor on this device/.test(s))).toEqual([]);
    await page.evaluate(() => {
      (globalThis as { __magNull?: boolean }).__magNull = false;
    });
    const back = Date.now();
    await feedUntil(page, cdp, flatReadings(200), near('magneticHeading', 200, 0.5), 20_000);
    console.log(`heading back ${((Date.now() - back) / 1000).toFixed(1)} s after the readings`);
    await context.close();
  }, 90_000);

  it('an accelerometer that reads NaN: no heading, and the page names the accelerometer, not the position it has', async () => {
    const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'], init: accelerometerThatReadsNaN });
    await feedFor(page, cdp, flatReadings(45), 4000);
    const d = await headingData(page);
    console.log(`accelerometer NaN: "${d.details}" / "${d.warnings}"`);
    expect(d.digits).toBe('---');
    expect(d.declination).not.toBe(''); // the position is there
    expect(d.details).not.toMatch(/needs a position/);
    expect(d.details).toMatch(/^True north · declination/);
    expect(d.warnings).toMatch(/accelerometer/);
    await page.evaluate(() => {
      (globalThis as { __accNaN?: boolean }).__accNaN = false;
    });
    await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
    await context.close();
  }, 60_000);
});
