/**
 * Builds the app once for every end-to-end file and serves it (vitest's globalSetup of the e2e
 * tier, vite.config.ts): the files run in parallel against the one build. The build goes to the
 * system's temporary folder, so a test run leaves the working tree as it found it.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { TestProject } from 'vitest/node';
import { serveBuiltApp } from '../helpers/app-server';
import { CHROME, haveChrome } from '../helpers/browser-harness';

declare module 'vitest' {
  export interface ProvidedContext {
    /** The served build's address, with a trailing slash ('' without Chromium: the files skip). */
    appUrl: string;
    /** The build's folder, for a test that serves its own changed copy of it. */
    appDir: string;
  }
}

export default async function setup(project: TestProject): Promise<() => Promise<void>> {
  if (!haveChrome) {
    if (process.env.CI) throw new Error(`CI needs Chromium at ${CHROME} for the end-to-end tests (.ci/run installs it)`);
    project.provide('appUrl', '');
    project.provide('appDir', '');
    return async () => {};
  }
  const dir = mkdtempSync(join(tmpdir(), 'compass-e2e-'));
  const { url, server } = await serveBuiltApp(dir);
  project.provide('appUrl', url);
  project.provide('appDir', dir);
  return async () => {
    await server.close();
    rmSync(dir, { recursive: true, force: true });
  };
}
