/**
 * What the end-to-end files share: a Chromium of their own on the one build that
 * tests/e2e/global-setup.ts serves, and the places they test at with the WMM's field there.
 */
import { inject } from 'vitest';
import { chromium, type Browser, type Page } from 'playwright-core';
import { nodeMagneticModel } from '../../src/node/node-model';
import { CHROME, CHROME_ARGS } from './browser-harness';

/** Launches a Chromium for one file (with `extraArgs`, such as a fake camera) and says where the app is. */
export async function launchOnApp(extraArgs: readonly string[] = []): Promise<{ browser: Browser; url: string; dir: string }> {
  const url = inject('appUrl');
  if (!url) throw new Error('no app is served: the e2e files run through vitest, whose globalSetup (tests/e2e/global-setup.ts) builds it');
  const browser = await chromium.launch({ executablePath: CHROME, args: [...CHROME_ARGS, ...extraArgs] });
  return { browser, url, dir: inject('appDir') };
}

export const model = nodeMagneticModel();
export const declinationAt = (lat: number, lon: number) => model.fieldAt(lat, lon, 0, Date.now()).declinationDeg;
/** Signed difference folded into [−180, 180), degrees. */
export const wrap = (d: number) => (((d % 360) + 540) % 360) - 180;
export const BERLIN = { latitude: 52.52, longitude: 13.405 };
export const CAPE_TOWN = { latitude: -33.9249, longitude: 18.4241 };
/** The field Cape Town has (the WMM's): weak, and pointing up out of the ground, as south of the magnetic equator. */
export const CAPE_TOWN_FIELD = (() => {
  const f = model.fieldAt(CAPE_TOWN.latitude, CAPE_TOWN.longitude, 0, Date.now());
  return { horizontalUt: f.horizontalIntensityUt, downUt: f.downUt };
})();

/** An element's data attributes, its text and whether it is hidden. */
export const data = (page: Page, id: string) =>
  page.evaluate(
    (i) => ({
      ...(document.getElementById(i)?.dataset ?? {}),
      text: document.getElementById(i)?.textContent ?? '',
      hidden: document.getElementById(i)?.hidden === true,
    }),
    id,
  ) as Promise<Record<string, string | undefined> & { text: string; hidden: boolean }>;
/** The heading as shown: its value in the chosen unit, the north it is from, and the digits. */
export const shown = (page: Page) =>
  page.evaluate(() => ({
    value: Number(document.getElementById('heading')!.dataset.shown),
    north: document.getElementById('heading')!.dataset.shownNorth,
    digits: document.getElementById('heading-digits')!.textContent,
  }));
