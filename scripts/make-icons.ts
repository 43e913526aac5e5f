/**
 * Renders the app icons (public/icons/*.png) from one SVG drawing in headless Chromium, so the
 * PNGs are reproducible: `npx tsx scripts/make-icons.ts` (needs CHROME_BIN or /usr/bin/chromium).
 * "any" icons are a round dial on transparency; maskable ones fill the square and keep the
 * drawing inside the central 80% circle that every mask shape leaves visible.
 */
import { writeFileSync } from 'node:fs';
import { chromium } from 'playwright-core';

function drawing(maskable: boolean): string {
  const scale = maskable ? 0.72 : 1;
  const bg = maskable ? '<rect x="-50" y="-50" width="100" height="100" fill="#000"/>' : '';
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="-50 -50 100 100">${bg}
  <g transform="scale(${scale})">
    <circle r="47" fill="#000" stroke="#b8c4d2" stroke-width="3"/>
    ${Array.from({ length: 12 }, (_, i) => `<line x1="0" y1="-44" x2="0" y2="${i % 3 ? -39 : -35}" stroke="#fff" stroke-width="${i % 3 ? 1.5 : 3}" transform="rotate(${i * 30})"/>`).join('')}
    <path d="M0,-34 L9,0 L-9,0 Z" fill="#ff4d40"/>
    <path d="M0,34 L9,0 L-9,0 Z" fill="#ffffff"/>
    <circle r="3.5" fill="#000"/>
  </g></svg>`;
}

const icons = [
  { file: 'icon-192.png', size: 192, maskable: false },
  { file: 'icon-512.png', size: 512, maskable: false },
  { file: 'maskable-192.png', size: 192, maskable: true },
  { file: 'maskable-512.png', size: 512, maskable: true },
  { file: 'apple-touch-icon-180.png', size: 180, maskable: true },
];

const browser = await chromium.launch({ executablePath: process.env.CHROME_BIN ?? '/usr/bin/chromium', args: ['--no-sandbox'] });
const page = await browser.newPage();
for (const icon of icons) {
  await page.setViewportSize({ width: icon.size, height: icon.size });
  await page.setContent(
    `<html><body style="margin:0;background:transparent">${drawing(icon.maskable).replace('<svg ', `<svg width="${icon.size}" height="${icon.size}" `)}</body></html>`,
  );
  writeFileSync(`public/icons/${icon.file}`, await page.screenshot({ omitBackground: true, type: 'png' }));
  console.log(`public/icons/${icon.file}`);
}
writeFileSync('public/favicon.svg', drawing(false).replace(/\n\s*/g, ''));
await browser.close();
