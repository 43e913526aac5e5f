/**
 * The built app in headless Chromium with virtual sensors: what a user sees, source by source.
 * Skipped where no Chromium is installed, except in CI, where it is required.
 */
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { PreviewServer } from 'vite';
import { chromium, type Browser } from 'playwright-core';
import { nodeMagneticModel } from '../../src/cli/node-model';
import { readTrace } from '../../src/core/trace';
import {
  CHROME, CHROME_ARGS, ALL_PERMISSIONS, feedFor, feedUntil, flatQuaternion, flatReadings, haveChrome, headingData, type HeadingData, headingError,
  near, openApp, push, ROOT, type SensorType, serveBuiltApp, tumbleReadings, uprightReadings,
} from '../../src/testing/browser-harness';

if (process.env.CI && !haveChrome) throw new Error(`CI needs Chromium at ${CHROME} for the end-to-end tests (.ci/run installs it)`);

const model = nodeMagneticModel();
const declinationAt = (lat: number, lon: number) => model.fieldAt(lat, lon, 0, Date.now()).declinationDeg;
const wrap = (d: number) => ((((d % 360) + 540) % 360) - 180);
const BERLIN = { latitude: 52.52, longitude: 13.405 };
const CAPE_TOWN = { latitude: -33.9249, longitude: 18.4241 };
/** The field Cape Town has (the WMM's): weak, and pointing up out of the ground, as south of the magnetic equator. */
const CAPE_TOWN_FIELD = (() => {
  const f = model.fieldAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude, 0, Date.now());
  return { horizontalUt: f.horizontalIntensityUt, downUt: f.downUt };
})();

/** Init scripts that take APIs away, so each source path can be reached in one browser. */
function withoutMagnetometer() {
  delete (window as unknown as Record<string, unknown>).Magnetometer;
}
function withoutGenericSensors() {
  for (const k of ['Magnetometer', 'Accelerometer', 'Gyroscope', 'AbsoluteOrientationSensor', 'RelativeOrientationSensor']) delete (window as unknown as Record<string, unknown>)[k];
}

describe.skipIf(!haveChrome)('the app in Chromium', () => {
  let server: PreviewServer;
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ server, url } = await serveBuiltApp('dist-e2e'));
    browser = await chromium.launch({ executablePath: CHROME, args: CHROME_ARGS });
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  /**
 * What iOS Safari has, run in the page before the app: no Generic Sensors and no
 * deviceorientationabsolute, the compass fields on the event, and a permission asked from a tap
 * (window.asked says it was).
 */
function likeIosSafari(): void {
  for (const k of ['Magnetometer', 'Accelerometer', 'Gyroscope', 'AbsoluteOrientationSensor', 'RelativeOrientationSensor']) delete (window as unknown as Record<string, unknown>)[k];
  delete (window as unknown as Record<string, unknown>).ondeviceorientationabsolute;
  delete (Window.prototype as unknown as Record<string, unknown>).ondeviceorientationabsolute;
  Object.defineProperty(DeviceOrientationEvent.prototype, 'webkitCompassHeading', { get: () => undefined, configurable: true });
  Object.defineProperty(DeviceOrientationEvent.prototype, 'webkitCompassAccuracy', { get: () => undefined, configurable: true });
  (DeviceOrientationEvent as unknown as { requestPermission: () => Promise<string> }).requestPermission = () => {
    (window as unknown as { asked: boolean }).asked = true;
    return Promise.resolve('granted');
  };
}

describe('magnetometer + accelerometer (the full path)', () => {
    it('flat in Berlin: the magnetic heading, plus the WMM declination for true north; then a turn the short way', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const decl = declinationAt(BERLIN.latitude, BERLIN.longitude);
      let d = await feedUntil(page, cdp, flatReadings(45), (x) => near('magneticHeading', 45, 0.5)(x) && x.declination !== '');
      expect(d.source).toBe('magnetometer');
      expect(d.badge).toMatch(/Magnetometer/);
      expect(Number(d.declination)).toBeCloseTo(decl, 1);
      expect(headingError(Number(d.trueHeading), 45 + decl)).toBeLessThan(0.5);
      expect(d.details).toMatch(/True north/);
      expect(d.details).toMatch(/WMM2025 until 2030-01-01/);
      expect(d.accuracy).not.toBe('');
      // Turn across north: 45° → 330° magnetic.
      d = await feedUntil(page, cdp, flatReadings(330), near('magneticHeading', 330, 0.5));
      expect(headingError(Number(d.trueHeading), 330 + decl)).toBeLessThan(0.5);
      await context.close();
    }, 60_000);

    it('a lasting disturbance without a gyroscope: flagged with the reason, held for a moment, then the needle follows a turn again (within 15 s), still flagged', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 10, 0.5));
      // Long enough for the engine to know the field of this place (its gates are wide until then).
      await feedFor(page, cdp, flatReadings(10), 6000);
      // A steel desk under the phone: 15 µT more field straight down, for good. The field is 30%
      // stronger than the place's, but bent little across the horizontal, so it can be followed.
      const desk = (h: number) => { const r = flatReadings(h); return { ...r, mag: [r.mag![0], r.mag![1], r.mag![2] - 15] }; };
      const flagged = await feedUntil(page, cdp, desk(10), (x) => /^Magnetic interference: the field is \d+% stronger than it has been here/.test(x.warnings));
      expect(flagged.digits).not.toBe('---');
      // The user turns to 100° while the desk is still there: the page follows within 15 s.
      const start = Date.now();
      const turned = await feedUntil(page, cdp, desk(100), near('magneticHeading', 100, 5), 15_000);
      console.log(`followed the turn ${((Date.now() - start) / 1000).toFixed(1)} s after it, flagged: ${turned.warnings}`);
      expect(turned.warnings).toMatch(/Magnetic interference/);
      expect(Number(turned.accuracy)).toBeGreaterThan(5);
      await context.close();
    }, 60_000);

    it('with a gyroscope: the page fuses it (fused, and the source line says so); the turning between 10 Hz readings is tested in the engine (attitude.test.ts)', async () => {
      const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer', 'gyroscope'] });
      const d = await feedUntil(page, cdp, { ...flatReadings(200), gyro: [0, 0, 0.0001] }, (x) => near('magneticHeading', 200, 0.5)(x) && x.fused === 'true');
      expect(d.source).toBe('magnetometer');
      expect(d.badge).toMatch(/Magnetometer \+ accelerometer \+ gyroscope/);
      await context.close();
    }, 60_000);

    it('upright: the heading is where the camera looks', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const d = await feedUntil(page, cdp, uprightReadings(120), near('magneticHeading', 120, 0.5));
      expect(d.source).toBe('magnetometer');
      await context.close();
    }, 60_000);

    it('landscape: the heading of the screen top as the user sees it', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      // Angle 90: the phone is turned counter-clockwise, its top edge 90° left of the screen's top.
      await cdp.send('Emulation.setDeviceMetricsOverride', { width: 800, height: 400, deviceScaleFactor: 1, mobile: true, screenOrientation: { type: 'landscapePrimary', angle: 90 } });
      await expect.poll(() => page.evaluate(() => screen.orientation.angle)).toBe(90);
      const d = await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 100, 0.5));
      expect(d.source).toBe('magnetometer');
      await context.close();
    }, 60_000);
  });

  describe('the other sources, best first', () => {
    it('AbsoluteOrientationSensor when there is no Magnetometer (Chrome on Android, no flag)', async () => {
      const { context, page, cdp } = await open(['accelerometer', 'absolute-orientation'], { init: withoutMagnetometer });
      const d = await feedUntil(page, cdp, flatQuaternion(200), near('magneticHeading', 200, 0.5));
      expect(d.source).toBe('absolute-orientation');
      expect(d.badge).toMatch(/orientation sensor/i);
      expect(headingError(Number(d.trueHeading), 200 + declinationAt(BERLIN.latitude, BERLIN.longitude))).toBeLessThan(0.5);
      // The OS does not say how good its heading is, and the page does not invent it.
      expect(d.accuracy).toBe('');
      expect(d.details).toMatch(/accuracy not given/);
      await context.close();
    }, 60_000);

    it('AbsoluteOrientationSensor with the Gyroscope beside it: fused, and a magnet that turns the orientation while the gyroscope is still does not turn the needle', async () => {
      const { context, page, cdp } = await open(['absolute-orientation', 'gyroscope'], { init: withoutMagnetometer });
      const still = { ...flatQuaternion(200), gyro: [0, 0, 0.0001] };
      let d = await feedUntil(page, cdp, still, (x) => near('magneticHeading', 200, 0.5)(x) && x.fused === 'true');
      expect(d.source).toBe('absolute-orientation');
      expect(d.badge).toMatch(/orientation sensor \+ gyroscope/i);
      expect(d.details).toMatch(/checked against the gyroscope/);
      expect(Number(d.accuracy)).toBeGreaterThan(0);
      // Long enough for the heading to be verified: a heading agreed for a moment only is not defended.
      await feedFor(page, cdp, still, 9000);
      // A magnet: the phone's own fusion turns 60° while the gyroscope says the phone did not move.
      const bent = { ...flatQuaternion(260), gyro: [0, 0, 0.0001] };
      d = await feedUntil(page, cdp, bent, (x) => /Magnetic interference: the phone's compass turned while the gyroscope says the phone did not/.test(x.warnings));
      expect(headingError(Number(d.magneticHeading), 200)).toBeLessThan(3);
      await feedFor(page, cdp, bent, 3000);
      d = await headingData(page);
      console.log(`bent orientation: the needle at ${d.magneticHeading}° (the orientation says 260°), ±${d.accuracy}`);
      expect(headingError(Number(d.magneticHeading), 200)).toBeLessThan(3);
      expect(d.warnings).toMatch(/Magnetic interference/);
      // The magnet goes: the orientation agrees again, and the warning goes with it.
      d = await feedUntil(page, cdp, still, (x) => x.warnings === '' && near('magneticHeading', 200, 1)(x));
      expect(d.fused).toBe('true');
      await context.close();
    }, 60_000);

    it('deviceorientationabsolute when there is no Generic Sensor API; with devicemotion\'s rotationRate beside it, fused', async () => {
      const { context, page, cdp } = await open(['absolute-orientation'], { init: withoutGenericSensors });
      const d = await feedUntil(page, cdp, flatQuaternion(75), near('magneticHeading', 75, 0.5));
      expect(d.source).toBe('deviceorientationabsolute');
      expect(d.fused).toBe('false');
      await context.close();
      // Chromium drives devicemotion from its gyroscope: rotationRate arrives, and the path is fused.
      const withGyro = await open(['absolute-orientation', 'gyroscope', 'accelerometer'], { init: withoutGenericSensors });
      const g = await feedUntil(withGyro.page, withGyro.cdp, { ...flatQuaternion(75), gyro: [0, 0, 0.0001], acc: [0, 0, 9.81] }, (x) => near('magneticHeading', 75, 0.5)(x) && x.fused === 'true', 15_000);
      expect(g.source).toBe('deviceorientationabsolute');
      expect(g.badge).toMatch(/Device orientation \+ gyroscope/);
      await withGyro.context.close();
    }, 60_000);

    it('iOS: a tap asks for permission, then webkitCompassHeading (plus the screen angle); a negative accuracy means "calibrate"', async () => {
      const { context, page } = await open([], { init: likeIosSafari });
      const fire = (heading: number, accuracy: number) => page.evaluate(([h, a]) => {
        const ev = new DeviceOrientationEvent('deviceorientation', { alpha: 0, beta: 0, gamma: 0, absolute: false });
        Object.defineProperties(ev, { webkitCompassHeading: { value: h }, webkitCompassAccuracy: { value: a } });
        window.dispatchEvent(ev);
      }, [heading, accuracy]);
      await expect.poll(() => page.isVisible('#start')).toBe(true);
      expect((await headingData(page)).status).toMatch(/Tap/);
      await page.click('#start');
      await expect.poll(() => page.evaluate(() => (window as unknown as { asked?: boolean }).asked)).toBe(true);
      let d = await headingData(page);
      for (let i = 0; i < 40 && !near('magneticHeading', 300, 0.5)(d); i++) { await fire(300, 8); await page.waitForTimeout(50); d = await headingData(page); }
      expect(d.source).toBe('webkit');
      expect(Number(d.accuracy)).toBeCloseTo(8, 5);
      expect(d.badge).toMatch(/iOS/);
      // Negative accuracy: iOS's compass is not calibrated; the page shows no heading and says what to do.
      for (let i = 0; i < 5; i++) { await fire(300, -1); await page.waitForTimeout(50); }
      d = await headingData(page);
      expect(d.magneticHeading).toBe('');
      expect(d.digits).toBe('---');
      expect(d.warnings).toMatch(/figure eight/);
      await context.close();
    }, 60_000);

    it('iOS with devicemotion\'s rotationRate: the compass heading is checked against the gyroscope, and a bend it does not show is ridden through', async () => {
      const { context, page } = await open([], {
        init: [likeIosSafari, () => {
          (DeviceMotionEvent as unknown as { requestPermission: () => Promise<string> }).requestPermission = () => {
            (window as unknown as { motionAsked: boolean }).motionAsked = true;
            return Promise.resolve('granted');
          };
          // iOS fires both events at 60 Hz: the compass heading (set by the test) and a still gyroscope.
          (window as unknown as { compass: number }).compass = 120;
          setInterval(() => {
            const ev = new DeviceOrientationEvent('deviceorientation', { alpha: 0, beta: 5, gamma: -3, absolute: false });
            Object.defineProperties(ev, { webkitCompassHeading: { value: (window as unknown as { compass: number }).compass }, webkitCompassAccuracy: { value: 10 } });
            window.dispatchEvent(ev);
            window.dispatchEvent(new DeviceMotionEvent('devicemotion', { rotationRate: { alpha: 0.001, beta: 0, gamma: 0 }, interval: 16 }));
          }, 16);
        }],
      });
      await expect.poll(() => page.isVisible('#start')).toBe(true);
      await page.click('#start');
      await expect.poll(() => page.evaluate(() => (window as unknown as { motionAsked?: boolean }).motionAsked)).toBe(true);
      await expect.poll(async () => { const x = await headingData(page); return x.fused === 'true' && near('magneticHeading', 120, 1)(x); }, { timeout: 10_000 }).toBe(true);
      let d = await headingData(page);
      expect(d.source).toBe('webkit');
      expect(d.badge).toMatch(/iOS compass \+ gyroscope/);
      await page.waitForTimeout(9000);
      // A magnet turns iOS's compass 50°; rotationRate says the phone did not turn.
      await page.evaluate(() => { (window as unknown as { compass: number }).compass = 170; });
      await page.waitForTimeout(3000);
      d = await headingData(page);
      console.log(`bent iOS compass: the needle at ${d.magneticHeading}° (iOS says 170°), ${d.warnings}`);
      expect(headingError(Number(d.magneticHeading), 120)).toBeLessThan(3);
      expect(d.warnings).toMatch(/the phone's compass turned while the gyroscope says the phone did not/);
      await context.close();
    }, 60_000);

    it('no sensors at all: "no compass sensor", and never a needle', async () => {
      const { context, page } = await open([]);
      await expect.poll(async () => (await headingData(page)).status, { timeout: 15_000 }).toMatch(/No compass sensor on this device/);
      const d = await headingData(page);
      expect(d.source).toBe('none');
      expect(d.trueHeading).toBe('');
      expect(d.digits).toBe('---');
      expect(d.badge).toBe('No compass sensor');
      await context.close();
    }, 60_000);

    it('permission withdrawn while running: the heading goes, and the page says what to do', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      await context.clearPermissions();
      await context.grantPermissions(['geolocation']);
      await feedFor(page, cdp, flatReadings(30), 2000);
      const d = await headingData(page);
      expect(d.digits).toBe('---');
      expect(d.source).toBe('none');
      expect(d.status).toMatch(/refused.*Allow motion sensors/);
      expect(d.badge).toBe('Sensors not allowed');
      await context.close();
    }, 60_000);

    it('hidden and shown again: a recording is flushed to storage when hidden; no "stopped" while hidden; the compass resumes', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      await page.click('#record');
      await page.click('#record-go');
      await feedFor(page, cdp, flatReadings(30), 500);
      const setVisibility = (state: 'hidden' | 'visible') => page.evaluate((v) => {
        Object.defineProperty(document, 'visibilityState', { get: () => v, configurable: true });
        document.dispatchEvent(new Event('visibilitychange'));
      }, state);
      await setVisibility('hidden');
      const chunks = async () => page.evaluate(() => new Promise<number>((resolve) => {
        const req = indexedDB.open('keyval-store');
        req.onsuccess = () => {
          const keys = req.result.transaction('keyval').objectStore('keyval').getAllKeys();
          keys.onsuccess = () => resolve((keys.result as string[]).filter((k) => /^rec\..*\.magnetometer\.\d+$/.test(String(k))).length);
        };
      }));
      await expect.poll(chunks).toBeGreaterThan(0);
      // Hidden pages get no readings: that is not a failure.
      await page.waitForTimeout(3500);
      expect((await headingData(page)).status).not.toMatch(/stopped/);
      await setVisibility('visible');
      await feedUntil(page, cdp, flatReadings(80), near('magneticHeading', 80, 1));
      await context.close();
    }, 60_000);

    it('motion sensors refused: says so and how to allow them', async () => {
      const { context, page } = await open(['magnetometer', 'accelerometer', 'absolute-orientation'], { permissions: ['geolocation'] });
      await expect.poll(async () => (await headingData(page)).status, { timeout: 15_000 }).toMatch(/refused.*Allow motion sensors/);
      expect((await headingData(page)).source).toBe('none');
      await context.close();
    }, 60_000);

    it('a Permissions-Policy that blocks the sensors: says so', async () => {
      const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { ...BERLIN, accuracy: 10 } });
      await context.route('**/*', async (route) => {
        const response = await route.fetch();
        const headers = { ...response.headers() };
        if (route.request().resourceType() === 'document') headers['permissions-policy'] = 'magnetometer=(), accelerometer=(), gyroscope=()';
        await route.fulfill({ response, headers });
      });
      const { page } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer', 'absolute-orientation'] });
      await expect.poll(async () => (await headingData(page)).status, { timeout: 15_000 }).toMatch(/Permissions-Policy/);
      expect((await headingData(page)).source).toBe('none');
      await context.close();
    }, 60_000);

    it('a sensor that stops: the heading goes blank and the page says so', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
      // No more readings: within a few seconds the stale heading must not be shown.
      await expect.poll(async () => (await headingData(page)).digits, { timeout: 10_000 }).toBe('---');
      expect((await headingData(page)).status).toMatch(/stopped/);
      // Readings again: the compass comes back by itself.
      await feedUntil(page, cdp, flatReadings(90), near('magneticHeading', 90, 0.5), 20_000);
      await context.close();
    }, 60_000);
  });

  describe('position and declination', () => {
    it('Cape Town: the declination follows the position (west, negative), is stored, and is there at once on the next start without a fix', async () => {
      const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { ...CAPE_TOWN, accuracy: 10 } });
      const { page, cdp } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer'] });
      const decl = declinationAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude);
      expect(decl).toBeLessThan(-20);
      let d = await feedUntil(page, cdp, flatReadings(0, CAPE_TOWN_FIELD), (x) => x.declination !== '' && x.magneticHeading !== '');
      expect(Number(d.declination)).toBeCloseTo(decl, 1);
      expect(headingError(Number(d.trueHeading), decl)).toBeLessThan(0.5);
      // The next start, with location now refused: the stored position gives true north at once.
      await context.clearPermissions();
      await context.grantPermissions(['accelerometer', 'gyroscope', 'magnetometer', 'screen-wake-lock']);
      await page.reload();
      // No sensor reading yet, and no fix: the declination is there from the stored position.
      await expect.poll(async () => (await headingData(page)).declination, { timeout: 3000 }).not.toBe('');
      expect(Number((await headingData(page)).declination)).toBeCloseTo(decl, 1);
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Location refused: using the position from/);
      await context.close();
    }, 60_000);

    it('no position at all: magnetic north, and it says so; a position or a declination typed in makes it true north', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer'], { permissions: ['accelerometer', 'gyroscope', 'magnetometer'], geolocation: null });
      let d = await feedUntil(page, cdp, flatReadings(100), near('magneticHeading', 100, 0.5));
      expect(d.trueHeading).toBe('');
      expect(d.details).toMatch(/Magnetic north · declination unknown/);
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Location refused: showing magnetic north/);
      // By hand: a bad entry is refused with the reason, a good one is used.
      await page.click('#open-settings');
      await page.fill('#declination', 'east-ish');
      await page.click('#save-declination');
      await expect.poll(() => page.textContent('#declination-error')).toMatch(/Enter the declination/);
      await page.fill('#declination', '−7,5');
      await page.click('#save-declination');
      d = await feedUntil(page, cdp, flatReadings(100), (x) => x.declination !== '');
      expect(Number(d.declination)).toBeCloseTo(-7.5, 5);
      expect(Number(d.trueHeading)).toBeCloseTo(92.5, 0);
      expect(d.details).toMatch(/set by hand/);
      // Back to automatic, then a position typed in: the WMM declination there.
      await page.click('#open-settings');
      await page.click('#auto-declination');
      await page.click('#open-settings');
      await page.fill('#lat', '-33.9249');
      await page.fill('#lon', '18.4241');
      await page.click('#save-position');
      d = await feedUntil(page, cdp, flatReadings(100), (x) => x.declination !== '' && Number(x.declination) < -20);
      expect(Number(d.declination)).toBeCloseTo(declinationAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude), 1);
      await context.close();
    }, 60_000);

    it('a damaged stored position is ignored with a message, and the app still runs', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer'], {
        permissions: ['accelerometer', 'gyroscope', 'magnetometer'], geolocation: null,
        init: () => { if (!sessionStorage.getItem('seeded')) { sessionStorage.setItem('seeded', '1'); localStorage.setItem('compass.position.v1', '{"latDeg": "north", "lonDeg": 999'); } },
      });
      await expect.poll(async () => (await headingData(page)).status).toMatch(/damaged and has been ignored/);
      await feedUntil(page, cdp, flatReadings(10), near('magneticHeading', 10, 0.5));
      expect(await page.evaluate(() => localStorage.getItem('compass.position.v1'))).toBeNull();
      await context.close();
    }, 60_000);
  });

  describe('in a vehicle', () => {
    it('moving fast: the GNSS course is offered with the difference; tapping it shows the course, source gnss', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      // Driving at 20 m/s on a course of 100° true; fixes once a second (each override is a new fix).
      let lat = BERLIN.latitude;
      const drive = async (ms: number) => {
        const until = Date.now() + ms;
        while (Date.now() < until) {
          lat += 0.0001;
          await cdp.send('Emulation.setGeolocationOverride', { latitude: lat, longitude: BERLIN.longitude, accuracy: 5, heading: 100, speed: 20 });
          for (let i = 0; i < 5; i++) { await push(cdp, flatReadings(30)); await page.waitForTimeout(110); }
        }
      };
      await drive(5000);
      await expect.poll(() => page.isVisible('#course'), { timeout: 10_000 }).toBe(true);
      expect(await page.textContent('#course-text')).toMatch(/Moving at 72 km\/h · GNSS course 100° · the compass differs by \d+°/);
      const decl = declinationAt(lat, BERLIN.longitude);
      expect(Number(await page.getAttribute('#course', 'data-difference'))).toBeCloseTo(wrap(30 + decl - 100), 0);
      await page.click('#course-toggle');
      await drive(1500);
      const d = await headingData(page);
      expect(d.source).toBe('gnss');
      expect(Number(d.trueHeading)).toBeCloseTo(100, 5);
      expect(await page.textContent('#course-text')).toMatch(/showing the GNSS course/);
      await context.close();
    }, 60_000);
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
        new MutationObserver(() => w.spokenAt.push(performance.now())).observe(document.getElementById('spoken')!, { childList: true, characterData: true, subtree: true });
      });
      for (let k = 0; k < 72; k++) { await push(cdp, flatReadings(90 + 4 * k)); await page.waitForTimeout(110); }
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
      await page.workers()[0].evaluate(() => { setTimeout(() => { throw new Error('injected crash'); }); });
      await feedUntil(page, cdp, flatReadings(50), near('magneticHeading', 50, 0.5));
      expect(await restarts()).toBe(1);
      // A worker that stops answering.
      await expect.poll(() => page.workers().length).toBe(1);
      await page.workers()[0].evaluate(() => { setTimeout(() => { for (;;) { /* hang */ } }); });
      const d = await feedUntil(page, cdp, flatReadings(55), (x) => near('magneticHeading', 55, 0.5)(x), 15_000);
      expect(await restarts()).toBe(2);
      // No new fix came in: the position was handed to the new workers by the page.
      expect(Number(d.declination)).toBeCloseTo(decl, 1);
      expect(headingError(Number(d.trueHeading), 55 + decl)).toBeLessThan(0.5);
      await context.close();
    }, 60_000);
  });

  describe('calibration', () => {
    it('guided: the rings fill as the phone tumbles, a fit is found, stored, and used on the next start; reset forgets it', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      const offset: [number, number, number] = [35, -20, 60];
      // The phone's own hard iron is there from the start: uncalibrated, the field it reads is
      // nothing like the Earth's here, so there is no heading, and the page says why and what to do.
      const before = await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [offset[0], 19 + offset[1], -46 + offset[2]] }, (x) => /^No heading: the field/.test(x.warnings));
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
      for (const until = Date.now() + 2000; Date.now() < until;) {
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
          IDBObjectStore.prototype.put = function () { throw new DOMException('The quota has been exceeded.', 'QuotaExceededError'); };
        },
      });
      await feedUntil(page, cdp, flatReadings(0), near('magneticHeading', 0, 1));
      await page.click('#open-calibration');
      const [fc] = await Promise.all([page.waitForEvent('filechooser'), page.click('#calibration-import-button')]);
      await fc.setFiles({ name: 'cal.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify({ solver: '4', offset: [10, 0, 0], softIron: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], fieldStrength: 49.8, fitErrorPercent: 1.1 })) });
      await expect.poll(async () => (await headingData(page)).status).toMatch(/could not be saved on this phone \(storage full or blocked\)/);
      await page.keyboard.press('Escape');
      await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [10, 19, -46] }, near('magneticHeading', 0, 0.5));
      await context.close();
    }, 60_000);

    it('import: a good file is used, a bad one is refused with the reason; a damaged stored record is ignored with a message', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(0), near('magneticHeading', 0, 1));
      await page.click('#open-calibration');
      const good = { solver: '4', offset: [10, 0, 0], softIron: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], fieldStrength: 49.8, fitErrorPercent: 1.1, samplesUsed: 200, coverage: 0.8 };
      const chooser = async (name: string, text: string) => {
        const [fc] = await Promise.all([page.waitForEvent('filechooser'), page.click('#calibration-import-button')]);
        await fc.setFiles({ name, mimeType: 'application/json', buffer: Buffer.from(text) });
      };
      await chooser('bad.json', JSON.stringify({ ...good, softIron: [[1, 2, 0], [0, 1, 0], [0, 0, 1]] }));
      await expect.poll(() => page.textContent('#calibration-error')).toMatch(/bad\.json: softIron must be symmetric/);
      await chooser('huge.json', ' '.repeat(100_000));
      await expect.poll(() => page.textContent('#calibration-error')).toMatch(/too large/);
      await chooser('good.json', JSON.stringify(good));
      await expect.poll(async () => (await headingData(page)).status).toMatch(/Imported the calibration from good\.json/);
      await page.keyboard.press('Escape');
      // The 10 µT x offset is now taken off: raw (10, 19, −46) reads north.
      await feedUntil(page, cdp, { acc: [0, 0, 9.81], mag: [10, 19, -46] }, near('magneticHeading', 0, 0.5));
      // A damaged record in IndexedDB: ignored, with a message.
      await page.evaluate(() => new Promise<void>((resolve, reject) => {
        const req = indexedDB.open('keyval-store');
        req.onsuccess = () => {
          const tx = req.result.transaction('keyval', 'readwrite');
          tx.objectStore('keyval').put({ format: 'compass-calibration', version: 1, solver: '10', offset: 'garbage' }, 'calibration.v1');
          tx.oncomplete = () => resolve();
          tx.onerror = () => reject(tx.error);
        };
        req.onerror = () => reject(req.error);
      }));
      await page.reload();
      await expect.poll(async () => (await headingData(page)).status).toMatch(/stored calibration: offset must be a list of 3 numbers.*ignored/);
      await context.close();
    }, 90_000);
  });

  describe('recorder and diagnostics', () => {
    it('records the raw streams into a v1 trace that the project reads, without the position unless asked; diagnostics show the field', async () => {
      const { context, page, cdp } = await open(['magnetometer', 'accelerometer']);
      await feedUntil(page, cdp, flatReadings(30), near('magneticHeading', 30, 1));
      await page.click('#open-diagnostics');
      // The virtual field is 19 µT horizontal and 46 µT down: |B| 49.8 µT, dip 67.6°; expected: the WMM's at Berlin.
      const expected = model.fieldAt(BERLIN.latitude, BERLIN.longitude, 0, Date.now()).totalIntensityUt.toFixed(1);
      // (The harness adds a real sensor's ±0.03 µT of noise, so the last digit may move.)
      await expect.poll(() => page.textContent('#diagnostics-summary')).toMatch(new RegExp(`^\\|B\\| 49\\.[789] µT \\(expected ${expected.replace('.', '\\.')}\\) · dip 67\\.[4-8]°$`));
      await page.keyboard.press('Escape');
      await page.click('#record');
      expect(await page.isChecked('#record-position')).toBe(false);
      await page.click('#record-go');
      await expect.poll(() => page.getAttribute('#record', 'data-recording')).toBe('true');
      for (let i = 0; i < 20; i++) { await push(cdp, flatReadings(30 + i)); await page.waitForTimeout(110); }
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

  describe('the PWA', () => {
    it('is installable (Page.getInstallabilityErrors is empty) and works offline after one visit', async () => {
      const dir = mkdtempSync(join(tmpdir(), 'compass-profile-'));
      const context = await chromium.launchPersistentContext(dir, {
        executablePath: CHROME, args: CHROME_ARGS, permissions: ALL_PERMISSIONS, geolocation: { ...CAPE_TOWN, accuracy: 10 },
      });
      try {
        const { page, cdp } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer'] });
        const manifest = await cdp.send('Page.getAppManifest');
        expect(manifest.errors).toEqual([]);
        await expect.poll(async () => (await cdp.send('Page.getInstallabilityErrors')).installabilityErrors, { timeout: 15_000 }).toEqual([]);
        const parsed = JSON.parse(manifest.data ?? '{}') as { display: string; icons: { sizes: string; purpose?: string }[] };
        expect(parsed.display).toBe('standalone');
        expect(parsed.icons.map((i) => `${i.sizes} ${i.purpose ?? 'any'}`)).toEqual(expect.arrayContaining(['192x192 any', '512x512 any', '192x192 maskable', '512x512 maskable']));
        await feedUntil(page, cdp, flatReadings(0, CAPE_TOWN_FIELD), (x) => x.declination !== '');
        // The service worker has cached everything and controls the page.
        await page.evaluate(() => navigator.serviceWorker.ready);
        await expect.poll(() => page.evaluate(() => document.body.dataset.offlineReady), { timeout: 15_000 }).toBe('true');
        await page.reload();
        await expect.poll(() => page.evaluate(() => navigator.serviceWorker.controller !== null)).toBe(true);
        // Offline, with no location either: the app loads, the worker and the WMM load, and
        // the stored position still gives true north.
        await context.setOffline(true);
        await context.clearPermissions();
        await context.grantPermissions(['accelerometer', 'gyroscope', 'magnetometer']);
        await page.reload();
        const d = await feedUntil(page, cdp, flatReadings(30, CAPE_TOWN_FIELD), (x) => near('magneticHeading', 30, 0.5)(x) && x.trueHeading !== '');
        expect(Number(d.declination)).toBeCloseTo(declinationAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude), 1);
        await context.setOffline(false);
      } finally {
        await context.close();
        rmSync(dir, { recursive: true, force: true });
      }
    }, 90_000);
    it('a new version: the page offers "Reload", and only the user’s tap switches to it', async () => {
      const dir = mkdtempSync(join(tmpdir(), 'compass-profile-'));
      const swFile = join(ROOT, 'dist-e2e', 'sw.js');
      const original = readFileSync(swFile, 'utf8');
      const context = await chromium.launchPersistentContext(dir, { executablePath: CHROME, args: CHROME_ARGS, permissions: ALL_PERMISSIONS, geolocation: { ...BERLIN, accuracy: 10 } });
      try {
        const { page } = await openApp(context, url, {});
        await expect.poll(() => page.evaluate(() => document.body.dataset.offlineReady), { timeout: 15_000 }).toBe('true');
        const firstScript = await page.evaluate(() => navigator.serviceWorker.controller?.scriptURL ?? (navigator.serviceWorker.ready.then((r) => r.active?.scriptURL)));
        expect(firstScript).toMatch(/sw\.js$/);
        // Deploy a new build (a changed service worker), and come back.
        writeFileSync(swFile, `${original}\n// next version\n`);
        await page.reload();
        await expect.poll(() => page.isVisible('#update'), { timeout: 15_000 }).toBe(true);
        const waiting = () => page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.waiting !== null);
        expect(await waiting()).toBe(true); // installed, but not in charge until the user says so
        await Promise.all([page.waitForEvent('load', { timeout: 15_000 }), page.click('#reload')]);
        await expect.poll(waiting).toBe(false);
      } finally {
        writeFileSync(swFile, original);
        await context.close();
        rmSync(dir, { recursive: true, force: true });
      }
    }, 90_000);
  });

  it('security: a strict CSP and a narrow Permissions-Policy, no violations and no request leaves the origin while it works', async () => {
    const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { ...BERLIN, accuracy: 10 } });
    const origins = new Set<string>();
    context.on('request', (r) => { origins.add(new URL(r.url()).origin); });
    await context.addInitScript(() => {
      (window as unknown as { violations: string[] }).violations = [];
      document.addEventListener('securitypolicyviolation', (e) => (window as unknown as { violations: string[] }).violations.push(`${e.violatedDirective} ${e.blockedURI}`));
    });
    const response = await context.request.get(url);
    // The camera only for the sun check's view (asked for when that button is tapped); never the microphone.
    expect(response.headers()['permissions-policy']).toMatch(/magnetometer=\(self\).*camera=\(self\), microphone=\(\)/);
    expect(response.headers()['content-security-policy']).toMatch(/default-src 'self'.*frame-ancestors 'none'/);
    const { page, cdp } = await openApp(context, url, { overrides: ['magnetometer', 'accelerometer'] });
    await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 1));
    // Use it: the dialogs, diagnostics, a lock, a recording.
    await page.click('#open-diagnostics'); await page.waitForTimeout(300); await page.keyboard.press('Escape');
    await page.click('#open-calibration'); await page.keyboard.press('Escape');
    await page.click('#lock');
    await page.click('#open-navigate'); await page.keyboard.press('Escape');
    await page.click('#open-browser-info'); await page.keyboard.press('Escape');
    const csp = await page.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
    expect(csp).toMatch(/script-src 'self'/);
    expect(await page.$$eval('script:not([src])', (s) => s.length)).toBe(0); // no inline scripts
    const allowed = await page.evaluate(() => (document as unknown as { featurePolicy?: { allowedFeatures(): string[] } }).featurePolicy?.allowedFeatures() ?? []);
    expect(allowed).toEqual(expect.arrayContaining(['accelerometer', 'gyroscope', 'magnetometer', 'geolocation', 'screen-wake-lock']));
    expect(allowed).not.toContain('microphone');
    expect(await page.evaluate(() => (window as unknown as { violations: string[] }).violations)).toEqual([]);
    expect([...origins]).toEqual([new URL(url).origin]);
    await context.close();
  }, 60_000);

  it('an insecure connection: says to use https, and shows no heading', async () => {
    const port = new URL(url).port;
    const insecure = await chromium.launch({ executablePath: CHROME, args: [...CHROME_ARGS, '--host-resolver-rules=MAP compass.test 127.0.0.1'] });
    try {
      const context = await insecure.newContext({ permissions: ALL_PERMISSIONS });
      const page = await context.newPage();
      await page.goto(`http://compass.test:${port}/`);
      expect(await page.evaluate(() => isSecureContext)).toBe(false);
      await expect.poll(async () => (await headingData(page)).status).toMatch(/secure connection.*https/);
      expect((await headingData(page)).source).toBe('none');
    } finally {
      await insecure.close();
    }
  }, 60_000);

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
