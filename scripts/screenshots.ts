/**
 * `npm run screenshots`: builds the app, opens each screen in headless Chromium with virtual
 * sensors and the longest content, and writes docs/screenshots/*.png (at twice the CSS pixels,
 * as a phone draws them). A script, not a test: tests never rewrite tracked files.
 */
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { chromium, type Page } from 'playwright-core';
import { CHROME, CHROME_ARGS, ROOT, feedFor } from '../tests/helpers/browser-harness';
import { serveBuiltApp } from '../tests/helpers/app-server';
import { LONGEST_LINK, VIEWPORTS, flat, longestScreen, newPhone, onDesk } from '../tests/e2e/screens-setup';

const OUT = join(ROOT, 'docs', 'screenshots');
mkdirSync(OUT, { recursive: true });
const { server, url } = await serveBuiltApp('dist-screenshots');
const browser = await chromium.launch({
  executablePath: CHROME,
  args: [...CHROME_ARGS, '--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream'],
});
const written: string[] = [];
const shot = async (page: Page, name: string) => {
  await page.screenshot({ path: join(OUT, `${name}.png`) });
  written.push(`${name}.png`);
};

try {
  // The main screen at the three sizes the layout is held to.
  for (const [name, viewport] of Object.entries(VIEWPORTS)) {
    const { context, page, cdp } = await newPhone(browser, viewport, 2);
    await longestScreen(page, cdp, url);
    await feedFor(page, cdp, onDesk(200), 500);
    await shot(page, `main-${name}`);
    await context.close();
  }
  {
    // Each dialog, opened from the main screen as a user does, with what it shows at its fullest
    // (the longest link, without the desk: a steady heading behind the dialogs).
    const { context, page, cdp } = await newPhone(browser, VIEWPORTS.portrait, 2);
    await page.goto(url + LONGEST_LINK);
    await feedFor(page, cdp, flat(200), 3000);
    {
      // Each dialog, opened from the main screen as a user does, with what it shows at its fullest.
      const open = async (button: string, file: string, before?: () => Promise<void>) => {
        await page.click(button);
        if (before) await before();
        await feedFor(page, cdp, flat(200), 400);
        await shot(page, file);
        await page.keyboard.press('Escape');
      };
      await open('#open-navigate', 'where-to', async () => {
        await page.fill('#place', '59,3293 18,0686 Stockholm');
      });
      await open('#open-follow', 'follow-bearing', async () => {
        await page.fill('#follow', '6400,5');
        await page.click('#follow-go');
      });
      await open('#open-settings', 'settings');
      await open('#open-calibration', 'calibration');
      await open('#open-diagnostics', 'diagnostics');
      await open('#open-browser-info', 'browser');
      await page.click('#record');
      await shot(page, 'record-start');
      await page.click('#record-go');
      await feedFor(page, cdp, flat(200), 2500);
      await shot(page, 'recording');
      await page.click('#record');
      await page.waitForSelector('#record-done[open]');
      await shot(page, 'record-done');
    }
    await context.close();
  }
  // Landscape dialogs: the calibration's discs beside its words.
  {
    const { context, page, cdp } = await newPhone(browser, VIEWPORTS.landscape, 2);
    await page.goto(url);
    await feedFor(page, cdp, flat(30), 1500);
    await page.click('#open-calibration');
    await feedFor(page, cdp, flat(30), 500);
    await shot(page, 'calibration-landscape');
    await context.close();
  }
} finally {
  await browser.close();
  await server.close();
}
console.log(`wrote ${written.length} screenshots to docs/screenshots/: ${written.join(', ')}`);
