/**
 * The forms and links as a user meets them (issues #21 and #20.4–5), in the built app in headless
 * Chromium with virtual sensors, at Helsinki: Enter (the keyboard's Go) does each form's main
 * action and a wrong entry is said beside its field; every minus and dash, and decimal commas,
 * give the right place or a refusal; a typed position survives location fixes; the QR code can be
 * scanned; a link's name cannot reorder the destination line; a stored sun correction out of
 * bounds is refused; a link's unit and north hold for that visit only; a refused link is said
 * where the destination is. Distances and bearings against the geodesic (tested against
 * GeographicLib in tests/nav/geodesy.test.ts), declinations against the WMM.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { nodeMagneticModel } from '../../src/node/node-model';
import { geodesicLeg } from '../../src/nav/geodesic';
import { feedFor, feedUntil, haveChrome, headingData, headingError } from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';
import { HELSINKI, HELSINKI_DECLINATION_DEG, STOCKHOLM, VIEWPORTS, flat, newPhone } from './screens-setup';

const model = nodeMagneticModel();
const declinationAt = (lat: number, lon: number) => model.fieldAt(lat, lon, 0, Date.now()).declinationDeg;
const SYDNEY = { lat: -33.8568, lon: 151.2153 };
const CAPE_TOWN = { lat: -33.9249, lon: 18.4241 };
const MINUSES = ['-', '\u2212', '\u2013', '\u2010', '\u2011', '\u2012', '\u2014', '\uFE63', '\uFF0D'];
const dataOf = (page: Page, id: string) =>
  page.evaluate(
    (i) => ({
      ...document.getElementById(i)!.dataset,
      text: document.getElementById(i)!.textContent ?? '',
      display: getComputedStyle(document.getElementById(i)!).display,
    }),
    id,
  ) as Promise<Record<string, string> & { text: string; display: string }>;
const isOpen = (page: Page, id: string) => page.evaluate((i) => (document.getElementById(i) as HTMLDialogElement).open, id);
/** A field's error is beside it: marked invalid, described by the error, the error says something. */
async function expectFieldError(page: Page, field: string, error: string, says: RegExp) {
  expect(await page.getAttribute(field, 'aria-invalid')).toBe('true');
  expect((await page.getAttribute(field, 'aria-describedby'))!.split(' ')).toContain(error.slice(1));
  expect(await page.textContent(error)).toMatch(says);
}

describe.skipIf(!haveChrome)('forms and links in Chromium', () => {
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
  });

  async function ready(path = '') {
    const phone = await newPhone(browser, VIEWPORTS.portrait);
    await phone.page.goto(url + path);
    await feedUntil(phone.page, phone.cdp, flat(20), (x) => x.trueHeading !== '' && x.declination !== '');
    return phone;
  }

  it("Enter in every field does the dialog's main action; a wrong entry is said beside its field and the dialog stays", async () => {
    const { context, page, cdp } = await ready();
    // Where to: a wrong place and Enter: refused beside the field, nothing closes.
    await page.click('#open-navigate');
    await page.fill('#place', 'abc');
    await page.press('#place', 'Enter');
    await expectFieldError(page, '#place', '#place-error', /is not a position\. Accepted/);
    expect(await isOpen(page, 'navigate')).toBe(true);
    // Decimal commas, read and shown before they are used; Enter in the name box goes there.
    await page.fill('#place', '59,3293 18,0686');
    const leg = geodesicLeg(HELSINKI.latitude, HELSINKI.longitude, STOCKHOLM.lat, STOCKHOLM.lon);
    await expect.poll(() => page.textContent('#place-decoded')).toBe(`59.32930° N, 18.06860° E · ${Math.round(leg.distanceM / 1000)} km (decimal degrees)`);
    expect(await page.getAttribute('#place', 'aria-invalid')).toBeNull();
    await page.fill('#place-name', 'Gamla stan');
    await page.press('#place-name', 'Enter');
    await expect.poll(() => isOpen(page, 'navigate')).toBe(false);
    await expect
      .poll(async () => (await dataOf(page, 'destination')).text)
      .toMatch(new RegExp(`^To Gamla stan: ${Math.round(leg.distanceM / 1000)} km at ${Math.round(leg.initialBearingDeg)}° T`));
    expect(Math.abs(Number((await dataOf(page, 'destination')).distanceM) - leg.distanceM)).toBeLessThan(1);
    // Follow a bearing: "abc" refused; 360 is north and is followed.
    await page.click('#open-follow');
    expect(await page.textContent('#follow-label')).toBe('Bearing in degrees from true north (0 to 360)');
    await page.fill('#follow', 'abc');
    await page.press('#follow', 'Enter');
    await expectFieldError(page, '#follow', '#follow-error', /from 0 to 360 degrees/);
    expect(await isOpen(page, 'follow-dialog')).toBe(true);
    await page.fill('#follow', '360');
    await page.press('#follow', 'Enter');
    await expect.poll(() => isOpen(page, 'follow-dialog')).toBe(false);
    expect(await page.textContent('#bearing')).toMatch(/^Bearing 0° T · back 180° T/);
    // Settings: the position, then the declination, each by Enter.
    await page.click('#open-settings');
    await page.fill('#lat', 'north');
    await page.press('#lat', 'Enter');
    await expectFieldError(page, '#lat', '#lat-error', /latitude as a number from −90 to 90/);
    await expectFieldError(page, '#lon', '#lon-error', /longitude as a number from −180 to 180/);
    await page.fill('#lat', '\u221233,9249');
    await page.fill('#lon', '18.4241');
    await page.press('#lon', 'Enter');
    await expect.poll(() => isOpen(page, 'settings')).toBe(false);
    let d = await feedUntil(page, cdp, flat(20), (x) => Math.abs(Number(x.declination) - declinationAt(CAPE_TOWN.lat, CAPE_TOWN.lon)) < 0.1);
    await page.click('#open-settings');
    await page.fill('#declination', 'east-ish');
    await page.press('#declination', 'Enter');
    await expectFieldError(page, '#declination', '#declination-error', /Enter the declination/);
    await page.fill('#declination', '\u20137,5');
    await page.press('#declination', 'Enter');
    await expect.poll(() => isOpen(page, 'settings')).toBe(false);
    d = await feedUntil(page, cdp, flat(20), (x) => x.declination === '-7.50');
    expect(d.details).toMatch(/set by hand/);
    await context.close();
  }, 90_000);

  it('a position typed by hand survives location fixes, says so, and gives way only when location is asked for again', async () => {
    const { context, page, cdp } = await ready();
    await page.click('#open-settings');
    await page.fill('#lat', String(CAPE_TOWN.lat));
    await page.fill('#lon', String(CAPE_TOWN.lon));
    await page.press('#lon', 'Enter');
    const capeTown = declinationAt(CAPE_TOWN.lat, CAPE_TOWN.lon);
    await feedUntil(page, cdp, flat(20), (x) => Math.abs(Number(x.declination) - capeTown) < 0.1);
    // The phone moves (a new fix, from Berlin): the typed position stays in use.
    await context.setGeolocation({ latitude: 52.52, longitude: 13.405, accuracy: 10 });
    await feedFor(page, cdp, flat(20), 3000);
    expect(Number((await headingData(page)).declination)).toBeCloseTo(capeTown, 1);
    await page.click('#open-settings');
    expect(await page.textContent('#position-now')).toMatch(
      /^Position entered by hand: −?-?33\.925°, 18\.424°\. It stays until you tap “Use location services again”/,
    );
    // Asked for again: the last fix (Berlin's, which came while the typed one was kept) is used at once.
    await page.click('#use-location');
    expect(await page.textContent('#position-now')).toMatch(/^Position from location services: 52\.520°, 13\.405°/);
    expect(await page.isVisible('#use-location')).toBe(false);
    await page.keyboard.press('Escape');
    await feedUntil(page, cdp, flat(20), (x) => Math.abs(Number(x.declination) - declinationAt(52.52, 13.405)) < 0.1);
    await context.close();
  }, 60_000);

  it('every minus and dash a keyboard or a copy gives, and decimal commas: the right place in Where to, or a refusal, never another place', async () => {
    const { context, page } = await ready();
    const sydney = geodesicLeg(HELSINKI.latitude, HELSINKI.longitude, SYDNEY.lat, SYDNEY.lon);
    const west = geodesicLeg(HELSINKI.latitude, HELSINKI.longitude, 60.1699, -24.9384);
    const go = async (text: string) => {
      await page.click('#open-navigate');
      await page.fill('#place', text);
      await page.press('#place', 'Enter');
    };
    for (const m of MINUSES) {
      for (const [text, leg] of [
        [`${m}33.8568, 151.2153`, sydney],
        [`60.1699, ${m}24.9384`, west],
        [`${m}33,8568 151,2153`, sydney],
      ] as const) {
        await go(text);
        await expect.poll(() => isOpen(page, 'navigate'), { message: text }).toBe(false);
        await expect.poll(async () => Math.abs(Number((await dataOf(page, 'destination')).distanceM) - leg.distanceM), { message: text }).toBeLessThan(1);
        expect(Math.abs(Number((await dataOf(page, 'destination')).bearingDeg) - leg.initialBearingDeg), text).toBeLessThan(0.01);
      }
    }
    // What could be read two ways is refused in place, and the destination stays what it was.
    for (const text of ['59,3293,18,0686', '59.3293 18,0686', `${MINUSES[1]}33°51′S 151°12′E`]) {
      await go(text);
      await expect.poll(() => page.getAttribute('#place', 'aria-invalid'), { message: text }).toBe('true');
      expect(await page.textContent('#place-error'), text).toMatch(/.{20,}/);
      await page.keyboard.press('Escape');
      expect(Math.abs(Number((await dataOf(page, 'destination')).distanceM) - sydney.distanceM), text).toBeLessThan(1);
    }
    await context.close();
  }, 120_000);

  it('the QR code of a destination is drawn at least 160 CSS px, with its quiet zone', async () => {
    const { context, page } = await ready(`#to=${STOCKHOLM.lat},${STOCKHOLM.lon}&name=Gamla%20stan`);
    await page.click('#open-navigate');
    await expect.poll(() => page.evaluate(() => (document.getElementById('qr') as HTMLCanvasElement).width)).toBeGreaterThan(21);
    const box = (await page.locator('#qr').boundingBox())!;
    expect(Math.min(box.width, box.height)).toBeGreaterThanOrEqual(160);
    // The canvas's border (the quiet zone) is white: a scanner finds the code's edges.
    const corner = await page.evaluate(() => Array.from((document.getElementById('qr') as HTMLCanvasElement).getContext('2d')!.getImageData(0, 0, 1, 1).data));
    expect(corner).toEqual([255, 255, 255, 255]);
    await context.close();
  }, 60_000);

  it("a link's name cannot rewrite the destination line: its bidi controls are stripped, and it is isolated so the distance reads where it belongs", async () => {
    // Arabic letters make the digits after them read right to left unless the name is isolated;
    // the override (U+202E) would turn the rest of the line round.
    const name = '\u202Eمقهى\u202C\u2067';
    const { context, page } = await ready(`#to=${STOCKHOLM.lat},${STOCKHOLM.lon}&name=${encodeURIComponent(name)}`);
    await expect.poll(async () => (await dataOf(page, 'destination')).distanceM).toBeTruthy();
    const m = await page.evaluate(() => {
      const line = document.getElementById('destination')!;
      const bdi = line.querySelector('bdi')!;
      const after = bdi.nextSibling as Text;
      const range = document.createRange();
      const at = after.data.indexOf('km');
      range.setStart(after, at - 4);
      range.setEnd(after, at + 2);
      return {
        name: bdi.textContent,
        isolation: getComputedStyle(bdi).unicodeBidi,
        text: line.textContent,
        nameRight: bdi.getBoundingClientRect().right,
        distanceLeft: range.getBoundingClientRect().left,
      };
    });
    expect(m.name).toBe('مقهى');
    expect(m.text).not.toMatch(/[\u202A-\u202E\u2066-\u2069\u200E\u200F\u061C]/);
    expect(m.isolation).toBe('isolate');
    expect(m.distanceLeft, JSON.stringify(m)).toBeGreaterThanOrEqual(m.nameRight);
    await context.close();
  }, 60_000);

  it('a stored sun correction out of bounds (+170° ± 0°, taken in 1970) is refused on load with a word, and not applied', async () => {
    const phone = await newPhone(browser, VIEWPORTS.portrait);
    await phone.page.addInitScript(() =>
      localStorage.setItem(
        'compass.navigation.v1',
        JSON.stringify({ unit: 'deg', north: 'true', correction: { offsetDeg: 170, uncertaintyDeg: 0, takenMs: 0 } }),
      ),
    );
    await phone.page.goto(url);
    const d = await feedUntil(phone.page, phone.cdp, flat(20), (x) => x.trueHeading !== '' && x.declination !== '');
    expect(d.status).toMatch(/The sun correction saved on this phone is \+170\.0°, more than a sighting corrects .* it was not applied/);
    expect(d.details).not.toMatch(/sun-corrected/);
    expect(headingError(Number(/^\d+/.exec(d.digits)![0]), 20 + HELSINKI_DECLINATION_DEG)).toBeLessThanOrEqual(0.6);
    await phone.context.close();
  }, 60_000);

  it("a link's unit and north hold for that visit only unless kept; a refused link is said where the destination is, naming a mistyped key", async () => {
    const { context, page, cdp } = await ready(`#to=${STOCKHOLM.lat},${STOCKHOLM.lon}&north=magnetic&unit=grad`);
    await expect.poll(() => page.textContent('#heading-north')).toBe('M');
    expect(await page.textContent('#heading-digits')).toMatch(/^\d+ gon$/);
    await page.click('#open-settings');
    expect(await page.textContent('#link-choice-text')).toBe('Magnetic north and gon: from the link you opened, for this visit only.');
    await page.keyboard.press('Escape');
    // The next visit, without the link: the saved choice (true north, degrees).
    const next = await context.newPage();
    const cdp2 = await context.newCDPSession(next);
    for (const type of ['magnetometer', 'accelerometer'] as const) await cdp2.send('Emulation.setSensorOverrideEnabled', { enabled: true, type });
    await next.goto(url);
    await feedUntil(next, cdp2, flat(20), (x) => x.trueHeading !== '' && x.declination !== '');
    expect(await next.textContent('#heading-north')).toBe('T');
    expect(await next.textContent('#heading-digits')).toMatch(/^\d+°$/);
    // Kept: then it is the saved choice.
    await page.click('#open-settings');
    await page.click('#keep-link-choice');
    expect(await page.isVisible('#link-choice')).toBe(false);
    await next.reload();
    await feedUntil(next, cdp2, flat(20), (x) => x.trueHeading !== '');
    await expect.poll(() => next.textContent('#heading-north')).toBe('M');
    // A mistyped key: refused in the destination's place, the key named; the old destination is not shown over it.
    await next.goto(`${url}#too=59.3,18.0`);
    await feedFor(next, cdp2, flat(20), 500);
    const refused = await dataOf(next, 'link-refused');
    expect(refused.display).not.toBe('none');
    expect(refused.text).toMatch(/does not know \("too"; it knows to, name, follow, north and unit\); it was not used/);
    expect((await dataOf(next, 'destination')).display).toBe('none');
    await next.click('#link-refused-ok');
    expect((await dataOf(next, 'destination')).display).not.toBe('none');
    void cdp;
    await context.close();
  }, 90_000);
});
