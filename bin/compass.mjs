#!/usr/bin/env node
/**
 * `npx compass …` (the `bin` of package.json): the command of docs/command.md, started
 * fast. Its TypeScript is bundled once, with the project's own Vite, into
 * node_modules/.compass-cli/compass.mjs, and plain Node runs the bundle; it is rebuilt when any of
 * its sources is newer. (Node 20 cannot run TypeScript itself, and compiling it on every call, as
 * `tsx` does, costs most of a second.)
 */
import { existsSync, mkdirSync, readdirSync, renameSync, rmSync, statSync } from 'node:fs';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { join } from 'node:path';

const root = fileURLToPath(new URL('..', import.meta.url));
const outDir = join(root, 'node_modules', '.compass-cli');
const bundle = join(outDir, 'compass.mjs');

/** The newest modification time under the command's sources, ms. */
function newest(dir) {
  let t = 0;
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    t = Math.max(t, e.isDirectory() ? newest(p) : statSync(p).mtimeMs);
  }
  return t;
}

const sourcesMs = Math.max(
  newest(join(root, 'src', 'core')),
  newest(join(root, 'src', 'cli')),
  newest(join(root, 'src', 'node')),
  newest(join(root, 'src', 'eval')),
  newest(join(root, 'src', 'sim')),
  statSync(join(root, 'package.json')).mtimeMs,
);
if (!existsSync(bundle) || statSync(bundle).mtimeMs < sourcesMs) {
  // Built aside and moved into place, so that two calls at once never run half a bundle.
  const aside = join(root, 'node_modules', `.compass-cli-${process.pid}`);
  const { build } = await import('vite');
  await build({
    configFile: false,
    root,
    logLevel: 'error',
    build: {
      ssr: join(root, 'src', 'cli', 'compass.ts'),
      outDir: aside,
      emptyOutDir: true,
      target: 'node20',
      minify: false,
      copyPublicDir: false,
      rollupOptions: { output: { format: 'es', entryFileNames: 'compass.mjs' } },
    },
  });
  mkdirSync(outDir, { recursive: true });
  renameSync(join(aside, 'compass.mjs'), bundle);
  rmSync(aside, { recursive: true, force: true });
}
await import(pathToFileURL(bundle).href);
