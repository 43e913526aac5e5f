/** tests/traces/index.json: the recorded and synthetic traces `compass report` scores, and how (which calibration run, the axis, the peers). */
import { join } from 'node:path';
import { BadInput, loadJsonFile } from '../node/trace-file';

export interface IndexEntry {
  file: string;
  calibration?: string;
  axis?: 'screen-up' | 'camera';
  peers?: string;
  peerSuffix?: string;
}

/** An index lists some dozens of traces; a megabyte is thousands. */
const MAX_INDEX_BYTES = 1 << 20;

const optionalString = (v: unknown) => v === undefined || typeof v === 'string';

export function readIndex(dir: string): IndexEntry[] {
  const file = join(dir, 'index.json');
  const v = loadJsonFile(file, MAX_INDEX_BYTES, 'an index');
  const list = typeof v === 'object' && v !== null ? (v as { traces?: unknown }).traces : undefined;
  if (!Array.isArray(list)) throw new BadInput(`${file}: must be {"traces": [{"file": …}, …]}`);
  list.forEach((x, i) => {
    const e = x as Record<string, unknown> | null;
    if (typeof e !== 'object' || e === null || Array.isArray(e) || typeof e.file !== 'string')
      throw new BadInput(`${file}: traces[${i}] must be an object with a "file" string`);
    if (!optionalString(e.calibration) || !optionalString(e.peers) || !optionalString(e.peerSuffix))
      throw new BadInput(`${file}: traces[${i}]: calibration, peers and peerSuffix must be strings where given`);
    if (e.axis !== undefined && e.axis !== 'screen-up' && e.axis !== 'camera')
      throw new BadInput(`${file}: traces[${i}]: axis must be "screen-up" or "camera" where given`);
  });
  return list as IndexEntry[];
}
