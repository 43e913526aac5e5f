/**
 * Driving the built app in headless Chromium (Debian's chromium + playwright-core) with
 * virtual sensors over CDP, as docs/testing.md ("The browser harness") describes. Shared by the
 * end-to-end tests and `npm run bench`; the build they drive is made and served by app-server.ts.
 */
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import type { Browser, BrowserContext, CDPSession, Page } from 'playwright-core';
import { latticeOrientation } from '../../src/sim/tumble';

export const CHROME = process.env.CHROME_BIN ?? '/usr/bin/chromium';
export const haveChrome = existsSync(CHROME);
export const ROOT = fileURLToPath(new URL('../../', import.meta.url));
export const CHROME_ARGS = [
  '--no-sandbox',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
  '--enable-features=GenericSensorExtraClasses',
];
export const ALL_PERMISSIONS = ['accelerometer', 'gyroscope', 'magnetometer', 'geolocation', 'screen-wake-lock'];

export type SensorType = 'magnetometer' | 'accelerometer' | 'gyroscope' | 'absolute-orientation';

export interface OpenOptions {
  overrides?: SensorType[];
  permissions?: string[];
  geolocation?: { latitude: number; longitude: number; accuracy?: number } | null;
  /** Run in the page before its scripts, in order (to remove APIs, or stub iOS ones); each must be self-contained. */
  init?: (() => void) | Array<() => void>;
  path?: string;
}

/** Opens the app in a new context of `browser`, or in an existing (persistent) context. */
export async function openApp(
  target: Browser | BrowserContext,
  url: string,
  o: OpenOptions = {},
): Promise<{ context: BrowserContext; page: Page; cdp: CDPSession }> {
  const context =
    'newContext' in target
      ? await target.newContext({
          permissions: o.permissions ?? ALL_PERMISSIONS,
          ...(o.geolocation === null ? {} : { geolocation: o.geolocation ?? { latitude: 52.52, longitude: 13.405, accuracy: 10 } }),
        })
      : target;
  const page = await context.newPage();
  for (const script of o.init === undefined ? [] : [o.init].flat()) await page.addInitScript(script);
  const cdp = await context.newCDPSession(page);
  for (const type of o.overrides ?? []) await cdp.send('Emulation.setSensorOverrideEnabled', { enabled: true, type });
  // The app starts its sensors as its module runs, before DOMContentLoaded, and gives up on one
  // that sends nothing for 3 s: the caller's first readings must not wait for the page's images.
  await page.goto(url + (o.path ?? ''), { waitUntil: 'domcontentloaded' });
  return { context, page, cdp };
}

const rad = (d: number) => (d * Math.PI) / 180;

/** A place's field, horizontal and down components, µT (Berlin is about 19 and 46). */
export interface Field {
  horizontalUt: number;
  downUt: number;
}
export const BERLIN_FIELD: Field = { horizontalUt: 19, downUt: 46 };

/** Flat, screen up, the device's top edge at magnetic heading h. */
export function flatReadings(topHeadingDeg: number, f: Field = BERLIN_FIELD): Readings {
  const h = rad(topHeadingDeg);
  return { acc: [0, 0, 9.81], mag: [-f.horizontalUt * Math.sin(h), f.horizontalUt * Math.cos(h), -f.downUt] };
}

/** Upright in portrait, top edge up, the back camera looking at magnetic heading h. */
export function uprightReadings(cameraHeadingDeg: number, f: Field = BERLIN_FIELD): Readings {
  const h = rad(cameraHeadingDeg);
  // Device axes in ENU: x (right) = (cos h, −sin h, 0), y = up, z (towards the viewer) = −forward.
  return { acc: [0, 9.81, 0], mag: [-f.horizontalUt * Math.sin(h), -f.downUt, -f.horizontalUt * Math.cos(h)] };
}

/** Flat AbsoluteOrientationSensor quaternion for a top edge at magnetic heading h (device → ENU). */
export function flatQuaternion(topHeadingDeg: number): Readings {
  const h = rad(topHeadingDeg);
  return { quat: { x: 0, y: 0, z: Math.sin(-h / 2), w: Math.cos(-h / 2) } };
}

export interface Readings {
  acc?: readonly number[];
  mag?: readonly number[];
  gyro?: readonly number[];
  quat?: { x: number; y: number; z: number; w: number };
}

/**
 * Pushes one set of readings. The magnetometer gets ±0.03 µT of noise, as a real one has (the
 * app takes bit-identical readings for seconds as a frozen sensor).
 */
function jitterQuat(q: { x: number; y: number; z: number; w: number }): { x: number; y: number; z: number; w: number } {
  const j = () => (Math.random() * 2 - 1) * 1e-7;
  const x = q.x + j(),
    y = q.y + j(),
    z = q.z + j(),
    w = q.w + j();
  const n = Math.hypot(x, y, z, w);
  return { x: x / n, y: y / n, z: z / n, w: w / n };
}

export async function push(cdp: CDPSession, r: Readings): Promise<void> {
  const xyz = (v: readonly number[], noise = 0) => ({
    xyz: { x: v[0] + noise * (Math.random() * 2 - 1), y: v[1] + noise * (Math.random() * 2 - 1), z: v[2] + noise * (Math.random() * 2 - 1) },
  });
  // The gyroscope first, so that it is fresh (within the engine's 250 ms) at the heading reading
  // that follows however slowly a loaded machine runs this loop, as a phone's 60 Hz one always is;
  // with a phone's noise, so that every push is a new reading (a sensor reports only changes).
  if (r.gyro) await cdp.send('Emulation.setSensorOverrideReadings', { type: 'gyroscope', reading: xyz(r.gyro, 1e-6) });
  if (r.acc) await cdp.send('Emulation.setSensorOverrideReadings', { type: 'accelerometer', reading: xyz(r.acc) });
  if (r.mag) await cdp.send('Emulation.setSensorOverrideReadings', { type: 'magnetometer', reading: xyz(r.mag, 0.03) });
  // A real orientation sensor's readings differ in their last digits (a sensor reports only
  // changes, and one that reports nothing looks stopped): 1e-7 of a unit quaternion.
  if (r.quat) await cdp.send('Emulation.setSensorOverrideReadings', { type: 'absolute-orientation', reading: { quaternion: jitterQuat(r.quat) } });
}

/**
 * Keeps pushing `r` (the magnetometer polls at 10 Hz, so every 110 ms) until `done` holds in
 * the page, or fails after `timeoutMs` with what the page showed.
 */
export async function feedUntil(page: Page, cdp: CDPSession, r: Readings, done: (d: HeadingData) => boolean, timeoutMs = 8000): Promise<HeadingData> {
  const until = Date.now() + timeoutMs;
  // Readings first: a page that has just started its sensors is waiting for them.
  let d: HeadingData | null = null;
  while (Date.now() < until) {
    await push(cdp, r);
    await page.waitForTimeout(110);
    d = await headingData(page);
    if (done(d)) return d;
  }
  throw new Error(`the page never got there; it shows ${JSON.stringify(d)}`);
}

/**
 * Keeps pushing `r` in the background (every 110 ms), as a phone's sensors go on while its user
 * taps through a dialog: the page blanks a heading whose sensor has been quiet for 2.5 s, and
 * restarts the sensor. Returns the stop, which waits for the last push.
 */
export function keepFeeding(page: Page, cdp: CDPSession, r: Readings): () => Promise<void> {
  let on = true;
  const loop = (async () => {
    while (on) {
      await push(cdp, r).catch(() => {});
      await page.waitForTimeout(110).catch(() => {});
    }
  })();
  return async () => {
    on = false;
    await loop;
  };
}

/**
 * A gyroscope that reads on its own, every `everyMs` (a phone's comes at 60 Hz, whatever the page
 * is doing), beside the slower loops that push the other sensors: the engine takes a gyroscope
 * older than 250 ms at a heading reading for none, and a loaded machine's 110 ms loop can stall
 * past that. Returns the stop.
 */
export function keepGyroscope(page: Page, cdp: CDPSession, gyroRadS: readonly number[], everyMs = 40): () => Promise<void> {
  let on = true;
  const loop = (async () => {
    while (on) {
      await push(cdp, { gyro: gyroRadS }).catch(() => {});
      await page.waitForTimeout(everyMs).catch(() => {});
    }
  })();
  return async () => {
    on = false;
    await loop;
  };
}

export async function feedFor(page: Page, cdp: CDPSession, r: Readings, ms: number): Promise<void> {
  const until = Date.now() + ms;
  while (Date.now() < until) {
    await push(cdp, r);
    await page.waitForTimeout(110);
  }
}

export interface HeadingData {
  trueHeading: string;
  magneticHeading: string;
  declination: string;
  source: string;
  accuracy: string;
  fused: string;
  status: string;
  details: string;
  warnings: string;
  badge: string;
  digits: string;
  spoken: string;
}

// A string, not a function: tools that run this file through esbuild (tsx, for the bench)
// would otherwise wrap inner functions in a helper the page does not have.
const READ_HEADING = `(() => {
  const h = document.getElementById('heading');
  const text = (id) => document.getElementById(id)?.textContent ?? '';
  const d = h ? h.dataset : {};
  return {
    trueHeading: d.trueHeading ?? '', magneticHeading: d.magneticHeading ?? '', declination: d.declination ?? '',
    source: d.source ?? '', accuracy: d.accuracy ?? '', fused: d.fused ?? '',
    status: text('status'), details: text('details'), warnings: text('warnings'), badge: text('source'), digits: text('heading-digits'), spoken: text('spoken'),
  };
})()`;

export async function headingData(page: Page): Promise<HeadingData> {
  return page.evaluate(READ_HEADING) as Promise<HeadingData>;
}

/** Smallest difference of two headings, degrees. */
export const headingError = (a: number, b: number) => Math.abs(((((a - b) % 360) + 540) % 360) - 180);

/** Settles within `deg` of `target`. */
export const near =
  (field: keyof HeadingData, target: number, deg = 1) =>
  (d: HeadingData) =>
    d[field] !== '' && headingError(Number(d[field]), target) < deg;

/**
 * The i-th of n orientations spread over every attitude (a Fibonacci sphere of "up" directions
 * in the device frame, each turned by the golden angle about it), with a hard-iron offset
 * added to the magnetometer: what a phone tumbled for calibration reads.
 */
export function tumbleReadings(i: number, n: number, offsetUt: [number, number, number], f: Field = BERLIN_FIELD): Readings {
  const { up, north } = latticeOrientation(i, n);
  return {
    acc: up.map((v) => 9.81 * v),
    mag: [0, 1, 2].map((k) => f.horizontalUt * north[k] - f.downUt * up[k] + offsetUt[k]),
  };
}
