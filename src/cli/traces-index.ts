/** tests/traces/index.json: the recorded and synthetic traces `compass report` scores, and how (which calibration run, the axis, the peers). */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { BadInput } from '../node/trace-file';

export interface IndexEntry { file: string; calibration?: string; axis?: 'screen-up' | 'camera'; peers?: string; peerSuffix?: string }

export function readIndex(dir: string): IndexEntry[] {
  const file = join(dir, 'index.json');
  let v: unknown;
  try {
    v = JSON.parse(readFileSync(file, 'utf8'));
  } catch (e) {
    throw new BadInput(`${file}: ${(e as NodeJS.ErrnoException).code ? `cannot read (${(e as NodeJS.ErrnoException).code})` : 'not valid JSON'}`);
  }
  const list = (v as { traces?: unknown }).traces;
  if (!Array.isArray(list) || !list.every((x) => typeof x === 'object' && x !== null && typeof (x as IndexEntry).file === 'string')) {
    throw new BadInput(`${file}: must be {"traces": [{"file": …}, …]}`);
  }
  return list as IndexEntry[];
}
