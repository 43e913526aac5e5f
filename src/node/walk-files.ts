/**
 * The tyrex walks from disk, for the command, the bench and the tests: the manifest
 * (tests/traces/tyrex/walks.json) and, from a directory that holds them (../shared/traces/tyrex/
 * when the workplace has it, or the subset in tests/traces/tyrex/), the walks and their
 * calibration runs, each calibration fitted once.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { type MagCalibration, type Trace } from '../core';
import type { WalkEntry } from '../eval/walks';
import { fitCalibration } from './fit-calibration';
import { loadTraceFile } from './trace-file';

export const ROOT = new URL('../../', import.meta.url).pathname;
export const MANIFEST = join(ROOT, 'tests/traces/tyrex/walks.json');
/** The whole set, where the workplace provides it. */
export const SHARED_WALKS = join(ROOT, '../shared/traces/tyrex');
export const TEST_WALKS = join(ROOT, 'tests/traces/tyrex');

export function readManifest(): WalkEntry[] {
  return (JSON.parse(readFileSync(MANIFEST, 'utf8')) as { walks: WalkEntry[] }).walks;
}

export interface LoadedWalk {
  entry: WalkEntry;
  trace: Trace;
  calibration: MagCalibration | null;
}

/** The walks of the manifest found in `dir`, with their calibrations (null where the run cannot be fitted). */
export function loadWalks(dir: string, filter: (w: WalkEntry) => boolean = () => true): LoadedWalk[] {
  const cals = new Map<string, MagCalibration | null>();
  const out: LoadedWalk[] = [];
  for (const entry of readManifest()) {
    if (!filter(entry)) continue;
    const file = join(dir, `${entry.walk}.trace.json.gz`);
    if (!existsSync(file)) continue;
    if (!cals.has(entry.calibration)) {
      const calFile = join(dir, `${entry.calibration}.trace.json.gz`);
      cals.set(entry.calibration, existsSync(calFile) ? fitCalibration(loadTraceFile(calFile)).calibration : null);
    }
    out.push({ entry, trace: loadTraceFile(file), calibration: cals.get(entry.calibration) ?? null });
  }
  return out;
}
