/**
 * The main screen with the longest content a user can give it (issue #21): a named destination, a
 * followed bearing, mils, grid north and an interference warning, at Helsinki heading for
 * Stockholm. Shared by the screen tests and `npm run screenshots`. Not a test file.
 */
import type { Browser, BrowserContext, CDPSession, Page } from 'playwright-core';
import { nodeMagneticModel } from '../../src/node/node-model';
import { feedFor, feedUntil, flatReadings, type Field, type Readings } from '../helpers/browser-harness';

export const HELSINKI = { latitude: 60.1699, longitude: 24.9384, accuracy: 8 };
export const STOCKHOLM = { lat: 59.3293, lon: 18.0686 };
const f = nodeMagneticModel().fieldAt(HELSINKI.latitude, HELSINKI.longitude, 0, Date.now());
/** The WMM's field at Helsinki, so the virtual magnetometer reads what a phone there does. */
export const HELSINKI_FIELD: Field = { horizontalUt: f.horizontalIntensityUt, downUt: f.downUt };
export const HELSINKI_DECLINATION_DEG = f.declinationDeg;

export const VIEWPORTS = {
  portrait: { width: 390, height: 844 },
  small: { width: 360, height: 640 },
  landscape: { width: 844, height: 390 },
} as const;

/** The link that asks for the most: a long name, a bearing to follow, grid north and NATO mils. */
export const LONGEST_LINK = `#to=${STOCKHOLM.lat},${STOCKHOLM.lon}&name=${encodeURIComponent('Gamla stan, Stockholm (the old town)')}&follow=245&north=grid&unit=mil-nato`;

export const flat = (topMagneticDeg: number): Readings => flatReadings(topMagneticDeg, HELSINKI_FIELD);
/** A steel desk under the phone: 15 µT more field straight down, for good (as in the interference test). */
export const onDesk = (topMagneticDeg: number): Readings => {
  const r = flat(topMagneticDeg);
  return { ...r, mag: [r.mag![0], r.mag![1], r.mag![2] - 15] };
};

export async function newPhone(
  browser: Browser,
  viewport: { width: number; height: number },
  scale = 1,
): Promise<{ context: BrowserContext; page: Page; cdp: CDPSession }> {
  const context = await browser.newContext({
    viewport,
    deviceScaleFactor: scale,
    reducedMotion: 'reduce',
    permissions: ['accelerometer', 'gyroscope', 'magnetometer', 'geolocation', 'screen-wake-lock'],
    geolocation: HELSINKI,
  });
  const page = await context.newPage();
  const cdp = await context.newCDPSession(page);
  for (const type of ['magnetometer', 'accelerometer'] as const) await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: true, type });
  return { context, page, cdp };
}

/** Opens the longest link and brings the page to a steady heading with the interference warning showing. */
export async function longestScreen(page: Page, cdp: CDPSession, url: string, topMagneticDeg = 200): Promise<void> {
  await page.goto(url + LONGEST_LINK);
  await feedUntil(page, cdp, flat(topMagneticDeg), (x) => x.trueHeading !== '' && x.digits !== '---', 15_000);
  // Long enough for the engine to know the field of this place, then the desk.
  await feedFor(page, cdp, flat(topMagneticDeg), 6000);
  await feedUntil(page, cdp, onDesk(topMagneticDeg), (x) => /Magnetic interference/.test(x.warnings) && x.digits !== '---', 15_000);
}
