/**
 * Navigating with the built app in headless Chromium (virtual sensors, geolocation): a destination
 * from a link, back bearings and mils, grid north, a malformed link, the sun check, the browser
 * screen. (The README's screenshots are made by `npm run screenshots`, not by a test.)
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { PreviewServer } from 'vite';
import { chromium, type Browser, type Page } from 'playwright-core';
import { nodeMagneticModel } from '../../src/cli/node-model';
import { geodesicLeg } from '../../src/nav/geodesic';
import { gridConvergenceDeg } from '../../src/nav/grid';
import { skyAt } from '../../src/nav/sky';
import { ALL_PERMISSIONS, CHROME, CHROME_ARGS, feedFor, feedUntil, flatReadings, haveChrome, headingError, near, openApp, serveBuiltApp, uprightReadings } from '../../src/testing/browser-harness';

if (process.env.CI && !haveChrome) throw new Error(`CI needs Chromium at ${CHROME} for the end-to-end tests (.ci/run installs it)`);

const model = nodeMagneticModel();
const BERLIN = { latitude: 52.52, longitude: 13.405, accuracy: 8 };
const GATE = { lat: 52.516275, lon: 13.377704 }; // the Brandenburg Gate
const declinationAt = (lat: number, lon: number) => model.fieldAt(lat, lon, 0, Date.now()).declinationDeg;
const wrap180 = (d: number) => ((((d % 360) + 540) % 360) - 180);
/** An element's data attributes, its text and whether it is hidden. */
const data = (page: Page, id: string) => page.evaluate((i) => ({ ...(document.getElementById(i)?.dataset ?? {}), text: document.getElementById(i)?.textContent ?? '', hidden: document.getElementById(i)?.hidden === true }), id) as Promise<Record<string, string | undefined> & { text: string; hidden: boolean }>;
const shown = (page: Page) => page.evaluate(() => ({ value: Number(document.getElementById('heading')!.dataset.shown), north: document.getElementById('heading')!.dataset.shownNorth, digits: document.getElementById('heading-digits')!.textContent }));
const markDeg = (page: Page, id: string) => page.evaluate((i) => {
  const m = document.getElementById(i)!;
  const r = /rotate\(([-\d.]+)\)/.exec(m.getAttribute('transform') ?? '');
  return m.getAttribute('visibility') === 'visible' && r ? Number(r[1]) : null;
}, id);

describe.skipIf(!haveChrome)('navigating in Chromium', () => {
  let server: PreviewServer;
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ server, url } = await serveBuiltApp('dist-e2e-nav'));
    // A fake back camera (a test pattern), so the sun check's camera view can be opened.
    browser = await chromium.launch({ executablePath: CHROME, args: [...CHROME_ARGS, '--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream'] });
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  it('a destination link: the dial marks it, the distance and bearing are the geodesic\'s, the turn is right; a back bearing and mils; grid north moves the number by the convergence', async () => {
    const { context, page, cdp } = await openApp(browser, url, { geolocation: BERLIN, overrides: ['magnetometer', 'accelerometer'], path: `#to=${GATE.lat},${GATE.lon}&name=Brandenburg%20Gate&follow=250` });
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

    // Mils (NATO): the heading, the bearing and the dial's numbers (in the settings).
    await page.click('#open-settings');
    await page.selectOption('#unit', 'mil-nato');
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

  it('a link\'s bearing in magnetic north is followed once the declination is known (the page opens before it is)', async () => {
    const { context, page, cdp } = await openApp(browser, url, { geolocation: BERLIN, overrides: ['magnetometer', 'accelerometer'], path: '#follow=245&north=magnetic' });
    await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '');
    await expect.poll(async () => (await data(page, 'bearing')).text, { timeout: 10_000 }).toMatch(/^Bearing 245° M · back 65° M · turn \d+° (left|right)/);
    expect(await page.getAttribute('#lock', 'aria-pressed')).toBe('true');
    expect(await page.textContent('#status')).not.toMatch(/followed once/);
    await context.close();
  }, 60_000);

  it('arrival: within twice the fix\'s stated accuracy the line says so', async () => {
    const { context, page, cdp } = await openApp(browser, url, { geolocation: { latitude: GATE.lat, longitude: GATE.lon, accuracy: 8 }, overrides: ['magnetometer', 'accelerometer'], path: `#to=${(GATE.lat + 0.0001).toFixed(6)},${GATE.lon}&name=Gate` });
    await feedUntil(page, cdp, flatReadings(20), (x) => x.trueHeading !== '');
    await expect.poll(async () => (await data(page, 'destination')).text, { timeout: 10_000 }).toBe('Arrived at Gate (within 16 m)');
    expect((await data(page, 'destination')).arrived).toBe('true');
    expect(await page.textContent('#heading-north')).toBe('T');
    await context.close();
  }, 60_000);

  it('a malformed or partial link is refused with a message, and no target appears', async () => {
    for (const [path, says] of [['#to=52.5163', /not a latitude,longitude pair/], ['#to=52.5,13.4&north=up', /not true, magnetic or grid/], ['#to=95,13', /not on the Earth/]] as const) {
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

  it('the sun check: a compass 3° east of the truth (a declination typed wrong) is found so, kept as a correction that is named, and dropped when the calibration changes', async () => {
    // A place where the sun is now 15–50° up, so the check can run whenever the test does.
    const now = Date.now();
    let place: { latitude: number; longitude: number; accuracy: number } | null = null;
    for (let lon = -180; lon < 180 && !place; lon += 5) {
      for (const lat of [0, 30, -30, 50]) {
        const a = skyAt(now + 60_000, lat, lon).sun.altitudeDeg;
        if (a > 15 && a < 50) { place = { latitude: lat, longitude: lon, accuracy: 10 }; break; }
      }
    }
    expect(place).not.toBeNull();
    const f = model.fieldAt(place!.latitude, place!.longitude, 0, now);
    const field = { horizontalUt: f.horizontalIntensityUt, downUt: f.downUt };
    const { context, page, cdp } = await openApp(browser, url, { geolocation: place, overrides: ['magnetometer', 'accelerometer'], permissions: [...ALL_PERMISSIONS, 'camera'] });
    await page.click('#open-settings');
    await page.fill('#declination', (f.declinationDeg + 3).toFixed(2));
    await page.click('#save-declination');
    await page.keyboard.press('Escape');
    // The top edge physically at the sun: the compass, with the declination 3° too far east, reads 3° east of it.
    const sunAz = () => skyAt(Date.now(), place!.latitude, place!.longitude).sun.azimuthDeg;
    const aim = () => flatReadings(sunAz() - f.declinationDeg, field);
    await feedUntil(page, cdp, aim(), (x) => x.trueHeading !== '' && headingError(Number(x.trueHeading), sunAz() + 3) < 0.5, 15_000);
    await page.click('#open-navigate');
    await page.click('#open-sun-check');
    await expect.poll(() => page.textContent('#sun-now')).toMatch(/The sun is at \d+° T, \d+° above the horizon/);
    await feedFor(page, cdp, aim(), 1500);
    await page.click('#sight');
    const r = await data(page, 'sun-result');
    expect(r.text).toMatch(/^The compass reads \d+\.\d° east of the sun ± \d+\.\d° \(by the top edge\)/);
    expect(Math.abs(Number(r.offset) - -3)).toBeLessThanOrEqual(Number(r.uncertainty));
    // Through the camera: the view opens behind the crosshair; upright, the camera on the sun.
    await page.click('#use-camera');
    await expect.poll(() => page.evaluate(() => (document.getElementById('sight-video') as HTMLVideoElement).videoWidth), { timeout: 10_000 }).toBeGreaterThan(0);
    expect(await page.isVisible('#sight-view')).toBe(true);
    const upright = () => uprightReadings(sunAz() - f.declinationDeg, field);
    await feedUntil(page, cdp, upright(), (x) => x.trueHeading !== '' && headingError(Number(x.trueHeading), sunAz() + 3) < 0.5, 15_000);
    await feedFor(page, cdp, upright(), 1500);
    await page.click('#sight');
    const viaCamera = await data(page, 'sun-result');
    expect(viaCamera.text).toMatch(/east of the sun ± \d+\.\d° \(through the camera\)/);
    expect(Math.abs(Number(viaCamera.offset) - -3)).toBeLessThanOrEqual(Number(viaCamera.uncertainty));
    expect(Number(viaCamera.uncertainty)).toBeLessThan(Number(r.uncertainty));
    await feedUntil(page, cdp, aim(), (x) => x.trueHeading !== '' && headingError(Number(x.trueHeading), sunAz() + 3) < 0.5, 15_000);
    await page.click('#keep-correction');
    expect(await page.textContent('#correction-now')).toMatch(/corrected by −\d\.\d° ±\d\.\d°, measured just now/);
    await page.keyboard.press('Escape');
    // Closing the dialog stops the camera.
    await expect.poll(() => page.evaluate(() => (document.getElementById('sight-video') as HTMLVideoElement).srcObject === null && !(document.getElementById('sun-check') as HTMLDialogElement).open)).toBe(true);
    await feedFor(page, cdp, aim(), 500);
    const corrected = await shown(page);
    expect(headingError(corrected.value, sunAz())).toBeLessThan(0.5);
    expect(await page.textContent('#details')).toMatch(/sun-corrected −\d\.\d° ±\d\.\d° \(just now\)/);
    // A new calibration: the correction no longer holds, and the page says so.
    await page.click('#open-calibration');
    await page.click('#calibration-reset');
    await page.click('#calibration-reset-confirm');
    await expect.poll(() => page.textContent('#status')).toMatch(/sun correction was dropped/);
    expect(await page.textContent('#details')).not.toMatch(/sun-corrected/);
    await context.close();
  }, 90_000);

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
