import { readFileSync } from 'node:fs';
import basicSsl from '@vitejs/plugin-basic-ssl';
import type { Plugin } from 'vite';
import { VitePWA } from 'vite-plugin-pwa';
import { configDefaults, defineConfig } from 'vitest/config';

/** The test folders that are tiers of their own; every other folder under tests/ is the unit tier. */
const TIERS = ['traces', 'properties', 'soak', 'e2e'];
/** Test files run at once (COMPASS_TEST_FILES overrides). */
const TEST_FILES_AT_ONCE = Number(process.env.COMPASS_TEST_FILES) || 3;

/** The security headers of public/_headers, parsed, so `npm run preview` (and the e2e tests) serve the build as a host would. */
function securityHeaders(): Record<string, string> {
  const headers: Record<string, string> = {};
  for (const line of readFileSync(new URL('./public/_headers', import.meta.url), 'utf8').split('\n')) {
    const m = /^\s+([A-Za-z-]+):\s*(.+)$/.exec(line);
    if (m) headers[m[1]] = m[2].trim();
  }
  return headers;
}

/**
 * The Content-Security-Policy as a meta tag too, for hosts that cannot set headers; only in the
 * build, because the dev server injects styles at run time. A meta tag cannot carry
 * frame-ancestors, so that part stays in the header.
 */
function cspMeta(): Plugin {
  const csp = securityHeaders()['Content-Security-Policy'].replace(/;\s*frame-ancestors[^;]*/, '');
  return {
    name: 'csp-meta',
    apply: 'build',
    transformIndexHtml: () => [{ tag: 'meta', attrs: { 'http-equiv': 'Content-Security-Policy', content: csp }, injectTo: 'head-prepend' }],
  };
}

export default defineConfig(({ command }) => ({
  plugins: [
    cspMeta(),
    // `npm start` serves over HTTPS with a self-signed certificate: phones only expose motion
    // sensors to secure contexts, and a phone reaches this machine by its LAN address, not localhost.
    ...(command === 'serve' && !process.env.VITEST && !process.env.COMPASS_HTTP ? [basicSsl()] : []),
    VitePWA({
      // The user decides when a new version takes over (the page shows "Reload").
      registerType: 'prompt',
      injectRegister: false,
      includeAssets: ['favicon.svg', 'icons/apple-touch-icon-180.png'],
      manifest: {
        name: 'True North Compass',
        short_name: 'Compass',
        description: 'A steady, honest, true-north compass that works offline.',
        start_url: '.',
        scope: '.',
        display: 'standalone',
        orientation: 'any',
        background_color: '#000000',
        theme_color: '#000000',
        icons: [
          { src: 'icons/icon-192.png', sizes: '192x192', type: 'image/png', purpose: 'any' },
          { src: 'icons/icon-512.png', sizes: '512x512', type: 'image/png', purpose: 'any' },
          { src: 'icons/maskable-192.png', sizes: '192x192', type: 'image/png', purpose: 'maskable' },
          { src: 'icons/maskable-512.png', sizes: '512x512', type: 'image/png', purpose: 'maskable' },
        ],
      },
      workbox: {
        // Everything the app needs offline, the worker (and the WMM coefficients inside it) included.
        globPatterns: ['**/*.{js,css,html,svg,png,webmanifest}'],
        navigateFallback: 'index.html',
        cleanupOutdatedCaches: true,
      },
    }),
  ],
  preview: { headers: securityHeaders() },
  worker: { format: 'es' },
  build: {
    target: 'es2022',
    // The page imports a few small helpers through src/core/index.ts, which also leads to the
    // engine and the magnetic model. Neither the core (pure by rule: its modules only define) nor
    // geomagnetism (CommonJS, so a bundler must assume the worst) does anything when loaded, so
    // what the page does not use is left out of its bundle (else about 8 kB of it).
    rolldownOptions: {
      treeshake: { moduleSideEffects: (id: string) => (/[\\/](src[\\/]core|node_modules[\\/]geomagnetism)[\\/]/.test(id) ? false : undefined) },
    },
  },
  test: {
    environment: 'node',
    testTimeout: 60_000,
    // Every test must make an assertion (tests/setup.ts).
    setupFiles: ['tests/setup.ts'],
    // vitest's default is one file at a time on two cores; the e2e files spend most of their time
    // waiting for the browser, so more files at once finish sooner (tests/README.md).
    maxWorkers: TEST_FILES_AT_ONCE,
    // The tiers of tests/README.md; `vitest run --project e2e` runs one. All share one pool (the
    // same maxWorkers and group), so the e2e files wait on Chromium while the others compute.
    projects: [
      { extends: true, test: { name: 'unit', include: ['tests/**/*.test.ts'], exclude: [...configDefaults.exclude, ...TIERS.map((t) => `tests/${t}/**`)] } },
      { extends: true, test: { name: 'traces', include: ['tests/traces/**/*.test.ts'] } },
      { extends: true, test: { name: 'properties', include: ['tests/properties/**/*.test.ts'] } },
      { extends: true, test: { name: 'soak', include: ['tests/soak/**/*.test.ts'] } },
      // The app is built once for all e2e files, and only when one of them runs.
      { extends: true, test: { name: 'e2e', include: ['tests/e2e/**/*.test.ts'], globalSetup: ['tests/e2e/global-setup.ts'] } },
    ],
  },
}));
