/**
 * The built app in headless Chromium with virtual sensors: the sources below the raw
 * magnetometer, best first (AbsoluteOrientationSensor, deviceorientationabsolute, iOS's
 * webkitCompassHeading), each with and without a gyroscope beside it.
 * Skipped where no Chromium is installed, except in CI, where it is required (global-setup.ts).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { type Browser } from 'playwright-core';
import { readTrace } from '../../src/core/trace';
import {
  feedFor,
  feedUntil,
  keepGyroscope,
  flatQuaternion,
  haveChrome,
  headingData,
  headingError,
  near,
  openApp,
  push,
  type SensorType,
} from '../helpers/browser-harness';
import { launchOnApp, BERLIN, declinationAt } from '../helpers/e2e-app';

/** Init scripts that take APIs away, so each source path can be reached in one browser. */
function withoutMagnetometer() {
  delete (window as unknown as Record<string, unknown>).Magnetometer;
}
function withoutGenericSensors() {
  for (const k of ['Magnetometer', 'Accelerometer', 'Gyroscope', 'AbsoluteOrientationSensor', 'RelativeOrientationSensor'])
    delete (window as unknown as Record<string, unknown>)[k];
}

/**
 * What iOS Safari has, run in the page before the app: no Generic Sensors and no
 * deviceorientationabsolute, the compass fields on the event, and a permission asked from a tap
 * (window.asked says it was).
 */
function likeIosSafari(): void {
  for (const k of ['Magnetometer', 'Accelerometer', 'Gyroscope', 'AbsoluteOrientationSensor', 'RelativeOrientationSensor'])
    delete (window as unknown as Record<string, unknown>)[k];
  delete (window as unknown as Record<string, unknown>).ondeviceorientationabsolute;
  delete (Window.prototype as unknown as Record<string, unknown>).ondeviceorientationabsolute;
  Object.defineProperty(DeviceOrientationEvent.prototype, 'webkitCompassHeading', { get: () => undefined, configurable: true });
  Object.defineProperty(DeviceOrientationEvent.prototype, 'webkitCompassAccuracy', { get: () => undefined, configurable: true });
  (DeviceOrientationEvent as unknown as { requestPermission: () => Promise<string> }).requestPermission = () => {
    (window as unknown as { asked: boolean }).asked = true;
    return Promise.resolve('granted');
  };
}

describe.skipIf(!haveChrome)('the app in Chromium: the other sources', () => {
  let browser: Browser;
  let url: string;
  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 60_000);
  afterAll(async () => {
    await browser?.close();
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
      const gyroscope = keepGyroscope(page, cdp, [0, 0, 0.0001]);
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
      d = await feedUntil(page, cdp, bent, (x) =>
        /Magnetic interference: the phone's compass turned while the gyroscope says the phone did not/.test(x.warnings),
      );
      expect(headingError(Number(d.magneticHeading), 200)).toBeLessThan(3);
      await feedFor(page, cdp, bent, 3000);
      d = await headingData(page);
      console.log(`bent orientation: the needle at ${d.magneticHeading}° (the orientation says 260°), ±${d.accuracy}`);
      expect(headingError(Number(d.magneticHeading), 200)).toBeLessThan(3);
      expect(d.warnings).toMatch(/Magnetic interference/);
      // The magnet goes: the orientation agrees again, and the warning goes with it.
      d = await feedUntil(page, cdp, still, (x) => x.warnings === '' && near('magneticHeading', 200, 1)(x));
      expect(d.fused).toBe('true');
      await gyroscope();
      await context.close();
    }, 60_000);

    it('a platform that stays 50° off the gyroscope-carried heading for 20 s: never a confident needle on either side (a ± of at least 25°, or no heading with the reason)', async () => {
      const { context, page, cdp } = await open(['absolute-orientation', 'gyroscope'], { init: withoutMagnetometer });
      const gyroscope = keepGyroscope(page, cdp, [0, 0, 0.0001]);
      const still = { ...flatQuaternion(200), gyro: [0, 0, 0.0001] };
      await feedUntil(page, cdp, still, (x) => near('magneticHeading', 200, 0.5)(x) && x.fused === 'true');
      await feedFor(page, cdp, still, 9000);
      // The phone's own compass goes 50° off and stays there; the gyroscope says the phone did not turn.
      // (Issue #22's bound. Before the conflict ± the ± met it exactly, at half the disagreement,
      // 25°; with it, ¾ of the gap plus the floor, ~39°. The mechanism itself: tests/core/platform-fusion.test.ts.)
      const off = { ...flatQuaternion(250), gyro: [0, 0, 0.0001] };
      const seen = { shown: 0, withheld: 0, narrowest: Infinity };
      for (const until = Date.now() + 20_000; Date.now() < until; ) {
        await push(cdp, off);
        await page.waitForTimeout(110);
        const d = await headingData(page);
        if (d.digits === '---') {
          seen.withheld++;
          // Withheld with its reason, said where the reading would be.
          expect(`${d.warnings} ${d.status} ${d.details}`).toMatch(/interference|compass turned|not known|disagree/i);
          continue;
        }
        seen.shown++;
        const acc = Number(d.accuracy);
        seen.narrowest = Math.min(seen.narrowest, acc);
        expect(
          acc,
          `the needle at ${d.magneticHeading}° with ±${d.accuracy}° while the phone's compass says 250° and the gyroscope 200°`,
        ).toBeGreaterThanOrEqual(25);
      }
      console.log(`50° off for 20 s: shown ${seen.shown} times (narrowest ±${seen.narrowest}°), withheld ${seen.withheld}`);
      await gyroscope();
      await context.close();
    }, 90_000);

    it("deviceorientationabsolute when there is no Generic Sensor API; with devicemotion's rotationRate beside it, fused", async () => {
      const { context, page, cdp } = await open(['absolute-orientation'], { init: withoutGenericSensors });
      const d = await feedUntil(page, cdp, flatQuaternion(75), near('magneticHeading', 75, 0.5));
      expect(d.source).toBe('deviceorientationabsolute');
      expect(d.fused).toBe('false');
      await context.close();
      // Chromium drives devicemotion from its gyroscope: rotationRate arrives, and the path is fused.
      const withGyro = await open(['absolute-orientation', 'gyroscope', 'accelerometer'], { init: withoutGenericSensors });
      const g = await feedUntil(
        withGyro.page,
        withGyro.cdp,
        { ...flatQuaternion(75), gyro: [0, 0, 0.0001], acc: [0, 0, 9.81] },
        (x) => near('magneticHeading', 75, 0.5)(x) && x.fused === 'true',
        15_000,
      );
      expect(g.source).toBe('deviceorientationabsolute');
      expect(g.badge).toMatch(/Device orientation \+ gyroscope/);
      await withGyro.context.close();
    }, 60_000);

    it('iOS: a tap asks for permission, then webkitCompassHeading (plus the screen angle); a negative accuracy means "calibrate"', async () => {
      const { context, page } = await open([], { init: likeIosSafari });
      const fire = (heading: number, accuracy: number) =>
        page.evaluate(
          ([h, a]) => {
            const ev = new DeviceOrientationEvent('deviceorientation', { alpha: 0, beta: 0, gamma: 0, absolute: false });
            Object.defineProperties(ev, { webkitCompassHeading: { value: h }, webkitCompassAccuracy: { value: a } });
            window.dispatchEvent(ev);
          },
          [heading, accuracy],
        );
      await expect.poll(() => page.isVisible('#start')).toBe(true);
      expect((await headingData(page)).status).toMatch(/Tap/);
      await page.click('#start');
      await expect.poll(() => page.evaluate(() => (window as unknown as { asked?: boolean }).asked)).toBe(true);
      let d = await headingData(page);
      for (let i = 0; i < 40 && !near('magneticHeading', 300, 0.5)(d); i++) {
        await fire(300, 8);
        await page.waitForTimeout(50);
        d = await headingData(page);
      }
      expect(d.source).toBe('webkit');
      expect(Number(d.accuracy)).toBeCloseTo(8, 5);
      expect(d.badge).toMatch(/iOS/);
      // Negative accuracy: iOS's compass is not calibrated; the page shows no heading and says what to do.
      for (let i = 0; i < 5; i++) {
        await fire(300, -1);
        await page.waitForTimeout(50);
      }
      d = await headingData(page);
      expect(d.magneticHeading).toBe('');
      expect(d.digits).toBe('---');
      expect(d.warnings).toMatch(/figure eight/);
      await context.close();
    }, 60_000);

    it("iOS with devicemotion's rotationRate: the compass heading is checked against the gyroscope, and a bend it does not show is ridden through", async () => {
      const { context, page } = await open([], {
        init: [
          likeIosSafari,
          () => {
            (DeviceMotionEvent as unknown as { requestPermission: () => Promise<string> }).requestPermission = () => {
              (window as unknown as { motionAsked: boolean }).motionAsked = true;
              return Promise.resolve('granted');
            };
            // iOS fires both events at 60 Hz: the compass heading (set by the test) and a still gyroscope.
            (window as unknown as { compass: number }).compass = 120;
            setInterval(() => {
              // (The gyroscope first: on a loaded machine the timer can stall for longer than the
              // engine's 250 ms gyroscope age, and the heading reading after it must find it fresh.)
              window.dispatchEvent(new DeviceMotionEvent('devicemotion', { rotationRate: { alpha: 0.001, beta: 0, gamma: 0 }, interval: 16 }));
              const ev = new DeviceOrientationEvent('deviceorientation', { alpha: 0, beta: 5, gamma: -3, absolute: false });
              Object.defineProperties(ev, {
                webkitCompassHeading: { value: (window as unknown as { compass: number }).compass },
                webkitCompassAccuracy: { value: 10 },
              });
              window.dispatchEvent(ev);
            }, 16);
          },
        ],
      });
      await expect.poll(() => page.isVisible('#start')).toBe(true);
      await page.click('#start');
      await expect.poll(() => page.evaluate(() => (window as unknown as { motionAsked?: boolean }).motionAsked)).toBe(true);
      await expect
        .poll(
          async () => {
            const x = await headingData(page);
            return x.fused === 'true' && near('magneticHeading', 120, 1)(x);
          },
          { timeout: 10_000 },
        )
        .toBe(true);
      let d = await headingData(page);
      expect(d.source).toBe('webkit');
      expect(d.badge).toMatch(/iOS compass \+ gyroscope/);
      // Recorded as iOS gives it, while the fused heading settles: the compass heading with its accuracy and tilt.
      await page.click('#record');
      await page.click('#record-go');
      await expect.poll(() => page.getAttribute('#record', 'data-recording')).toBe('true');
      await page.waitForTimeout(2000);
      await page.click('#record');
      await expect.poll(() => page.isVisible('#record-done')).toBe(true);
      expect(await page.textContent('#record-summary')).toMatch(/iOS compass \d+/);
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#record-save')]);
      const recorded = readTrace(JSON.parse(readFileSync(await download.path(), 'utf8')), 'recorded on iOS');
      const ios = recorded.compassHeading!;
      expect(ios.rows).toBeGreaterThan(20);
      expect([...ios.values.subarray(0, 5)].slice(1)).toEqual([120, 10, 5, -3]);
      expect(recorded.gyroscope!.rows).toBeGreaterThan(20);
      await page.keyboard.press('Escape');
      await page.waitForTimeout(7000);
      // A magnet turns iOS's compass 50°; rotationRate says the phone did not turn.
      await page.evaluate(() => {
        (window as unknown as { compass: number }).compass = 170;
      });
      await page.waitForTimeout(3000);
      d = await headingData(page);
      console.log(`bent iOS compass: the needle at ${d.magneticHeading}° (iOS says 170°), ${d.warnings}`);
      expect(headingError(Number(d.magneticHeading), 120)).toBeLessThan(3);
      expect(d.warnings).toMatch(/the phone's compass turned while the gyroscope says the phone did not/);
      await context.close();
    }, 60_000);
  });

  async function open(overrides: SensorType[], o: Parameters<typeof openApp>[2] = {}) {
    return openApp(browser, url, { overrides, ...o });
  }
});
