/**
 * Readings the engine refuses, in the built app: a saturated magnetometer (3000 µT), one that
 * sends NaN, and sensor time running backwards (init scripts wrap the Magnetometer's getters
 * where CDP cannot send them). The old heading must go within a second, and the line under the
 * rose must say why, in the words of ui/words.ts for the engine's reason.
 *
 * Run against the engine before it stated these reasons, all three failed as issue #20 reports:
 * the readings were skipped and the old heading held.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser } from 'playwright-core';
import { feedUntil, flatReadings, haveChrome, headingData, near, openApp, push } from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';

/** While `__magBad` is 'nan', the Magnetometer reads NaN; while 'backwards', its timestamps run back 50 ms a reading. */
function magnetometerThatMisbehaves(): void {
  const M = (window as unknown as { Magnetometer?: { prototype: object } }).Magnetometer;
  if (!M) return;
  const bad = () => (globalThis as { __magBad?: string }).__magBad;
  for (const axis of ['x', 'y', 'z']) {
    const get = Object.getOwnPropertyDescriptor(M.prototype, axis)?.get;
    if (get)
      Object.defineProperty(M.prototype, axis, {
        configurable: true,
        get(this: object) {
          return bad() === 'nan' ? NaN : get.call(this);
        },
      });
  }
  const stamp = Object.getOwnPropertyDescriptor(Object.getPrototypeOf(M.prototype), 'timestamp')?.get;
  // Per sensor: its last true timestamp, and the time last given for it.
  const clock = new WeakMap<object, { last: number; given: number }>();
  if (stamp) {
    Object.defineProperty(M.prototype, 'timestamp', {
      configurable: true,
      get(this: object) {
        const t = stamp.call(this) as number;
        const c = clock.get(this) ?? { last: NaN, given: t };
        clock.set(this, c);
        // While 'backwards', each new reading is given a time 50 ms before the one before it.
        if (t !== c.last) c.given = bad() === 'backwards' ? c.given - 50 : t;
        c.last = t;
        return c.given;
      },
    });
  }
}

describe.skipIf(!haveChrome)('readings the engine refuses (Chromium)', () => {
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
  });

  /**
   * Pushes `r` for a second of the sensor's readings (ten at its 10 Hz, 110 ms apart), then reads
   * the page: counted in readings, not by the wall clock, which a loaded machine stretches so that
   * fewer readings arrive in its second than a phone's sensor sends.
   */
  const afterOneSecond = async (page: Parameters<typeof headingData>[0], cdp: Parameters<typeof push>[0], r: Parameters<typeof push>[1]) => {
    for (let i = 0; i < 10; i++) {
      await push(cdp, r);
      await page.waitForTimeout(110);
    }
    return headingData(page);
  };

  for (const [what, bad, words] of [
    ['saturated at 3000 µT', null, /magnetometer reads a field far stronger than the Earth’s and is saturated/],
    ['sending NaN', 'nan', /magnetometer sends readings that are not numbers/],
    ['with time running backwards', 'backwards', /sensors’ clock runs backwards/],
  ] as const) {
    it(`a magnetometer ${what}: the heading goes within a second, and the page says why`, async () => {
      const { context, page, cdp } = await openApp(browser, url, { overrides: ['magnetometer', 'accelerometer'], init: magnetometerThatMisbehaves });
      await feedUntil(page, cdp, flatReadings(45), near('magneticHeading', 45, 0.5));
      if (bad)
        await page.evaluate((b) => {
          (globalThis as { __magBad?: string }).__magBad = b;
        }, bad);
      const d = await afterOneSecond(page, cdp, bad ? flatReadings(45) : { acc: [0, 0, 9.81], mag: [3000, 0, 0] });
      expect(d.digits).toBe('---');
      expect(d.warnings).toMatch(words);
      await context.close();
    }, 60_000);
  }
});
