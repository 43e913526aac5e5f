/**
 * The browser figures for `npm run bench`: the built app in headless Chromium with virtual
 * sensors (tests/helpers/browser-harness.ts), measured by the page itself (`?metrics`, src/page/metrics.ts).
 */
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { chromium, type CDPSession, type Page } from 'playwright-core';
import {
  ALL_PERMISSIONS,
  CHROME,
  CHROME_ARGS,
  ROOT,
  feedUntil,
  flatQuaternion,
  flatReadings,
  haveChrome,
  near,
  openApp,
  push,
  type Readings,
} from '../tests/helpers/browser-harness';
import { serveBuiltApp } from '../tests/helpers/app-server';

type Report = (name: string, value: string) => void;
interface Metrics {
  latencyMs: number[];
  toFrameMs: number[];
  deliveryMs: number[];
  pipelineMs: number[];
  workPerFrameMs: number[];
  firstHeadingMs: number | null;
}

const pct = (xs: number[], p: number) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length ? s[Math.min(s.length - 1, Math.floor((p / 100) * s.length))] : NaN;
};
const mean = (xs: number[]) => xs.reduce((a, b) => a + b, 0) / xs.length;
const readMetrics = async (page: Page) => JSON.parse((await page.evaluate('JSON.stringify(window.__compassMetrics)')) as string) as Metrics;

/** Turns the phone slowly for `ms`, pushing readings as fast as CDP takes them. */
async function turn(page: Page, cdp: CDPSession, make: (deg: number) => Readings, ms: number): Promise<void> {
  const t0 = Date.now();
  while (Date.now() - t0 < ms) {
    await push(cdp, make((((Date.now() - t0) / 1000) * 20) % 360));
    await page.waitForTimeout(8);
  }
}

export async function browserFigures(report: Report): Promise<void> {
  if (!haveChrome) {
    report('browser figures', `skipped: no Chromium at ${CHROME}`);
    return;
  }
  const { url, server } = await serveBuiltApp('dist-bench');
  const browser = await chromium.launch({ executablePath: CHROME, args: CHROME_ARGS });
  try {
    // Reading → drawn, and main-thread work, on the two main paths.
    const paths: Array<{
      name: string;
      overrides: ('magnetometer' | 'accelerometer' | 'absolute-orientation')[];
      init?: () => void;
      make: (d: number) => Readings;
    }> = [
      { name: 'magnetometer 10 Hz + accelerometer 60 Hz', overrides: ['magnetometer', 'accelerometer'], make: flatReadings },
      {
        name: 'AbsoluteOrientationSensor 60 Hz',
        overrides: ['absolute-orientation'],
        init: new Function('delete window.Magnetometer; delete window.Accelerometer;') as () => void,
        make: flatQuaternion,
      },
    ];
    for (const p of paths) {
      const { context, page, cdp } = await openApp(browser, url, { overrides: p.overrides, init: p.init, path: '?metrics' });
      await feedUntil(page, cdp, p.make(0), near('magneticHeading', 0, 1));
      await page.evaluate(
        'window.__compassMetrics.latencyMs.length = 0; window.__compassMetrics.toFrameMs.length = 0; window.__compassMetrics.deliveryMs.length = 0; window.__compassMetrics.pipelineMs.length = 0; window.__compassMetrics.workPerFrameMs.length = 0;',
      );
      await turn(page, cdp, p.make, 10_000);
      const m = await readMetrics(page);
      report(
        `browser, ${p.name}: reading → DOM updated, ms p50 / p95 (n=${m.latencyMs.length})`,
        `${pct(m.latencyMs, 50).toFixed(1)} / ${pct(m.latencyMs, 95).toFixed(1)}`,
      );
      report(
        `browser, ${p.name}: of which the browser's sensor delivery (timestamp → event), ms p50 / p95`,
        `${pct(m.deliveryMs, 50).toFixed(1)} / ${pct(m.deliveryMs, 95).toFixed(1)}`,
      );
      report(
        `browser, ${p.name}: of which this app (event → worker → DOM), ms p50 / p95`,
        `${pct(m.pipelineMs, 50).toFixed(1)} / ${pct(m.pipelineMs, 95).toFixed(1)}`,
      );
      report(`browser, ${p.name}: reading → next animation frame, ms p50 / p95`, `${pct(m.toFrameMs, 50).toFixed(1)} / ${pct(m.toFrameMs, 95).toFixed(1)}`);
      report(
        `browser, ${p.name}: main-thread work per frame, ms mean / p95 (n=${m.workPerFrameMs.length})`,
        `${mean(m.workPerFrameMs).toFixed(3)} / ${pct(m.workPerFrameMs, 95).toFixed(3)}`,
      );
      await context.close();
    }

    // Reload → first heading, with readings already flowing (as on a phone), first visit and repeat visits (service worker).
    {
      const context = await browser.newContext({ permissions: ALL_PERMISSIONS, geolocation: { latitude: 52.52, longitude: 13.405, accuracy: 10 } });
      const { page, cdp } = await openApp(context, url, {
        overrides: ['absolute-orientation'],
        init: new Function('delete window.Magnetometer;') as () => void,
        path: '?metrics',
      });
      let stop = false;
      const pump = (async () => {
        while (!stop) {
          await push(cdp, flatQuaternion(10)).catch(() => {});
          await new Promise((r) => setTimeout(r, 10));
        }
      })();
      const times: number[] = [];
      for (let i = 0; i < 6; i++) {
        if (i > 0) await page.reload();
        // Polled with evaluate (waitForFunction's string predicate is an eval, which the app's CSP forbids).
        for (let k = 0; k < 200 && !(await page.evaluate('!!(window.__compassMetrics && window.__compassMetrics.firstHeadingMs !== null)')); k++)
          await page.waitForTimeout(50);
        times.push((await readMetrics(page)).firstHeadingMs!);
      }
      stop = true;
      await pump;
      report(
        'browser, reload → first heading, ms (first visit; then median of 5 repeat visits)',
        `${times[0].toFixed(0)}; ${pct(times.slice(1), 50).toFixed(0)}`,
      );
      await context.close();
    }
  } finally {
    await browser.close();
    await server.close();
  }

  // The JavaScript a phone downloads, gzipped.
  const assets = join(ROOT, 'dist-bench', 'assets');
  const gz = (f: string) => gzipSync(readFileSync(join(assets, f)), { level: 9 }).length / 1024;
  const js = readdirSync(assets).filter((f) => f.endsWith('.js'));
  const worker = js.filter((f) => f.startsWith('compass.worker')).reduce((a, f) => a + gz(f), 0);
  const main = js.filter((f) => f.startsWith('index')).reduce((a, f) => a + gz(f), 0);
  const box = js.filter((f) => f.startsWith('workbox-window')).reduce((a, f) => a + gz(f), 0);
  // Chunks only some screens load (navigation's geodesic, grid, place reader and QR code; the sky).
  const lazy = js.filter((f) => !f.startsWith('compass.worker') && !f.startsWith('index') && !f.startsWith('workbox-window'));
  const sw = gzipSync(readFileSync(join(ROOT, 'dist-bench', 'sw.js'))).length / 1024;
  report(
    'build, gzipped JS the main screen loads: main + workbox-window (budget 60), KB',
    `${main.toFixed(1)} + ${box.toFixed(1)} = ${(main + box).toFixed(1)}`,
  );
  report('build, gzipped JS of the worker, KB', worker.toFixed(1));
  report('build, gzipped JS loaded when a screen needs it, KB', lazy.map((f) => `${f.replace(/-[\w-]{8}\.js$/, '')} ${gz(f).toFixed(1)}`).join(', '));
  report('build, gzipped service worker (sw.js, not counted above), KB', sw.toFixed(1));
}
