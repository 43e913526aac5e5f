/**
 * The built app, served as a host would serve it: built once into a folder and served on
 * 127.0.0.1 with the headers of public/_headers (vite.config.ts `preview`). Apart from the
 * browser harness so that the e2e files, which only drive the page, do not load Vite.
 */
import { build, preview, type PreviewServer } from 'vite';
import { ROOT } from './browser-harness';

/** Builds the app into `outDir` (an absolute path, or one relative to the project root). */
export async function buildApp(outDir: string): Promise<void> {
  // Plain HTTP: 127.0.0.1 is a secure context without TLS, and the browser needs no certificate.
  process.env.COMPASS_HTTP = '1';
  await build({ root: ROOT, logLevel: 'error', build: { outDir, emptyOutDir: true } });
}

/** Serves a build on 127.0.0.1 with the host's headers (public/_headers), on a free port. */
export async function serveApp(outDir: string): Promise<{ url: string; server: PreviewServer }> {
  const server = await preview({
    root: ROOT,
    logLevel: 'error',
    build: { outDir },
    preview: { port: 0, host: '127.0.0.1', strictPort: false, allowedHosts: ['compass.test'] },
  });
  return { url: server.resolvedUrls!.local[0], server };
}

/** Builds the app into `outDir` and serves it. */
export async function serveBuiltApp(outDir: string): Promise<{ url: string; server: PreviewServer }> {
  await buildApp(outDir);
  return serveApp(outDir);
}
