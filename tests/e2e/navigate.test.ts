/**
 * Navigating with the built app in headless Chromium (virtual sensors, geolocation): a destination
 * from a link, back bearings and mils, grid north, arrival, a malformed link, a place typed as
 * MGRS, and the browser screen. The sun check is in sun-check.test.ts; the README's screenshots are
 * made by `npm run screenshots`, not by a test.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { geodesicLeg } from '../../src/nav/geodesic';
import { gridConvergenceDeg } from '../../src/nav/grid';
import { feedFor, feedUntil, flatReadings, haveChrome, headingError, keepFeeding, near, openApp } from '../helpers/browser-harness';
import { data, declinationAt, launchOnApp, shown } from '../helpers/e2e-app';

const BERLIN = { latitude: 52.52, longitude: 13.405, accuracy: 8 };
const GATE = { lat: 52.516275, lon: 13.377704 }; // the Brandenburg Gate
const wrap180 = (d: number) => (((d % 360) + 540) % 360) - 180;
/** Where a mark on the dial points, degrees, or null when it is not shown. */
const markDeg = (page: Page, id: string) =>
  page.evaluate((i) => {
    const m = document.getElementById(i)!;
    const r = /rotate\(([-\d.]+)\)/.exec(m.getAttribute('transform') ?? '');
    return m.getAttribute('visibility') === 'visible' && r ? Number(r[1]) : null;
  }, id);

describe.skipIf(!haveChrome)('navigating in Chromium', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
  });

  it("a destination link: the dial marks it, the distance and bearing are the geodesic's, the turn is right; a back bearing and mils; grid north moves the number by the convergence", async () => {
    const { context, page, cdp } = await openApp(browser, url, {
      geolocation: BERLIN,
      overrides: ['magnetometer', 'accelerometer'],
      path: `#to=${GATE.lat},${GATE.lon}&name=Brandenburg%20Gate&follow=250`,
    });
    const decl = declinationAt(BERLIN.latitude, BERLIN.longitude);
    await feedUntil(page, cdp, flatReadings(20), (x) => near('magneticHeading', 20, 0.5)(x) && x.trueHeading !== '');
    const leg = geodesicLeg(BERLIN.latitude, BERLIN.longitude, GATE.lat, GATE.lon);
    await expect.poll(async () => (await data(page, 'destination')).bearingDeg, { timeout: 10_000 }).toBeTruthy();
    const d = await data(page, 'destination');
    expect(Math.abs(Number(d.distanceM) - leg.distanceM)).toBeLessThan(1);
    expect(Math.abs(Number(d.bearingDeg) - leg.initialBearingDeg)).toBeLessThan(0.01);
    expect(d.text).toMatch(new RegExp(`^To Brandenburg Gate: ${(leg.distanceM / 1000).toFixed(1)} km at ${Math.round(leg.initialBearingDeg)}° T`));
    // The phone's top edge is at 20° magnetic, i.e. 20 + decl true: the destination is that far round.
    const turn = wrap180(leg.initialBearingDeg - (20 + decl));
    expect(Math.abs(Number(d.turnDeg) - turn)).toBeLessThan(1);
    expect(d.text).toMatch(new RegExp(`turn ${Math.round(Math.abs(turn))}° ${turn > 0 ? 'right' : 'left'}`));
    expect(headingError((await markDeg(page, 'destination-mark'))!, leg.initialBearingDeg)).toBeLessThan(0.01);
    // The link's bearing to follow, with its back bearing.
    const bearing = await data(page, 'bearing');
    expect(bearing.hidden).toBe(false);
    expect(bearing.text).toMatch(/^Bearing 250° T · back 70° T · turn \d+° (left|right)/);
    expect(await page.getAttribute('#lock', 'aria-pressed')).toBe('true');

    // Mils (NATO, in the settings): the heading, the bearing and the dial's numbers. The phone goes
    // on sensing while the dialog is open.
    await page.click('#open-settings');
    const feeding = keepFeeding(page, cdp, flatReadings(20));
    await page.selectOption('#unit', 'mil-nato');
    await expect.poll(async () => (await shown(page)).digits).toMatch(/ mil$/);
    let s = await shown(page);
    expect(Math.abs(s.value - ((20 + decl) * 6400) / 360)).toBeLessThan(10);
    expect(s.digits).toMatch(/^\d+ mil$/);
    expect((await data(page, 'bearing')).text).toMatch(/^Bearing 4444 mil T · back 1244 mil T/);
    // The ring's numbers at round mils (every 500), not degrees turned into mils (533, 1067…).
    const labels = await page.$$eval('#labels text', (t) => t.map((x) => x.textContent));
    expect(labels).toContain('500');
    expect(labels).not.toContain('533');

    // Grid north: the number moves by the convergence at the position (about −1.3° in Berlin, west of zone 33's meridian).
    await page.selectOption('#unit', 'deg');
    await page.selectOption('#north', 'grid');
    const gamma = gridConvergenceDeg(BERLIN.latitude, BERLIN.longitude)!;
    await expect.poll(async () => (await shown(page)).north).toBe('grid');
    await feeding();
    await feedFor(page, cdp, flatReadings(20), 500);
    s = await shown(page);
    expect(headingError(s.value, 20 + decl - gamma)).toBeLessThan(0.5);
    expect(await page.textContent('#details')).toMatch(new RegExp(`Grid north \\(convergence −${Math.abs(gamma).toFixed(1)}°\\)`));
    await page.keyboard.press('Escape');
    // Kept between visits.
    const again = await context.newPage();
    await again.goto(url);
    await expect.poll(() => again.evaluate(() => (document.getElementById('north') as HTMLSelectElement).value)).toBe('grid');
    await context.close();
  }, 90_000);

  it("a link's bearing in magnetic north is followed once the declination is known (the page opens before it is)", async () => {
    const { context, page, cdp } = await openApp(browser, url, {
      geolocation: BERLIN,
      overrides: ['magnetometer', 'accelerometer'],
      path: '#follow=245&north=magnetic',
    });
    await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '');
    await expect.poll(async () => (await data(page, 'bearing')).text, { timeout: 10_000 }).toMatch(/^Bearing 245° M · back 65° M · turn \d+° (left|right)/);
    expect(await page.getAttribute('#lock', 'aria-pressed')).toBe('true');
    expect(await page.textContent('#status')).not.toMatch(/followed once/);
    await context.close();
  }, 60_000);

  it("arrival: within twice the fix's stated accuracy the line says so", async () => {
    const { context, page, cdp } = await openApp(browser, url, {
      geolocation: { latitude: GATE.lat, longitude: GATE.lon, accuracy: 8 },
      overrides: ['magnetometer', 'accelerometer'],
      path: `#to=${(GATE.lat + 0.0001).toFixed(6)},${GATE.lon}&name=Gate`,
    });
    await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '');
    await expect.poll(async () => (await data(page, 'destination')).text, { timeout: 10_000 }).toBe('Arrived at Gate (within 16 m)');
    expect((await data(page, 'destination')).arrived).toBe('true');
    expect(await page.textContent('#heading-north')).toBe('T');
    await context.close();
  }, 60_000);

  it('a malformed or partial link is refused with a message, and no target appears', async () => {
    for (const [path, says] of [
      ['#to=52.5163', /not a latitude,longitude pair/],
      ['#to=52.5,13.4&north=up', /not true, magnetic or grid/],
      ['#to=95,13', /not on the Earth/],
    ] as const) {
      const { context, page, cdp } = await openApp(browser, url, { geolocation: BERLIN, overrides: ['magnetometer', 'accelerometer'], path });
      await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '', 10_000);
      // Said where the destination would be.
      expect((await data(page, 'link-refused')).text).toMatch(says);
      expect((await data(page, 'link-refused')).hidden).toBe(false);
      expect((await data(page, 'destination')).hidden).toBe(true);
      expect(await markDeg(page, 'destination-mark')).toBeNull();
      await context.close();
    }
  }, 90_000);

  it('a destination typed as MGRS from the dialog, kept among the recent ones', async () => {
    const { context, page, cdp } = await openApp(browser, url, { geolocation: BERLIN, overrides: ['magnetometer', 'accelerometer'] });
    await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '');
    await page.click('#open-navigate');
    await page.fill('#place', 'not a place');
    await page.click('#go');
    await expect.poll(() => page.textContent('#place-error')).toMatch(/is not a position\. Accepted/);
    await page.fill('#place', '33U UU 89918 19699');
    await page.fill('#place-name', 'Gate');
    await page.click('#go');
    await expect.poll(async () => (await data(page, 'destination')).text, { timeout: 10_000 }).toMatch(/^To Gate: /);
    await page.click('#open-navigate');
    await expect.poll(() => page.textContent('#recent')).toMatch(/Gate · 52\.51\d\d, 13\.37\d\d/);
    expect(await page.isVisible('#qr')).toBe(true);
    await context.close();
  }, 60_000);

  it('what this browser gives: the running source, measured rates, permissions and the flag, as copyable text', async () => {
    const { context, page, cdp } = await openApp(browser, url, { geolocation: BERLIN, overrides: ['magnetometer', 'accelerometer'] });
    await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '');
    await feedFor(page, cdp, flatReadings(20), 2000);
    await page.click('#open-browser-info');
    await expect.poll(() => page.textContent('#browser-info-text')).toMatch(/Running: Magnetometer \+ accelerometer/);
    const text = (await page.textContent('#browser-info-text'))!;
    expect(text).toMatch(/Sources found: Magnetometer \+ accelerometer, Phone orientation sensor/);
    expect(text).toMatch(/magnetometer: \d+\.\d Hz/);
    expect(text).toMatch(/Permissions: magnetometer granted/);
    expect(text).toMatch(/Raw magnetometer: exposed/);
    await context.close();
  }, 60_000);
});
