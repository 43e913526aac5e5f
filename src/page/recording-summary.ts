/**
 * What a recording's file holds and what it lacks, in words: said when it is stopped, and when
 * one left unfinished is offered again, so a cut (storage full, the page closed, a damaged
 * piece) is never passed over in silence.
 */
import type { AssembledRecording } from './trace-assembly';
import type { StreamName } from './trace-recording';
import { clock } from '../ui/clock';
import { count } from '../ui/words';

/** "12 kB", "3.4 MB": small files are not "0.00 MB". */
export const fileSize = (bytes: number): string => (bytes < 1e6 ? `${Math.max(1, Math.round(bytes / 1e3))} kB` : `${(bytes / 1e6).toFixed(1)} MB`);

/** The part of a recording that never reached storage (storage full, then the page closed), seconds of the recording. */
export interface LostSpan {
  fromS: number;
  toS: number;
}

export interface SummaryContext {
  keepPosition: boolean;
  /** Offered again after the page went away without the recording being stopped. */
  unfinished: boolean;
  /** Seconds of the file that are only in memory: storage has not taken them yet. */
  onlyInMemoryS: number;
  lost: LostSpan | null;
}

const PIECE: Record<StreamName, string> = {
  magnetometer: 'magnetometer',
  accelerometer: 'accelerometer',
  gyroscope: 'gyroscope',
  orientation: 'orientation',
  screen: 'screen angle',
  compassHeading: 'iOS compass',
  geolocation: 'position',
};

export function describeRecording(a: AssembledRecording, c: SummaryContext): string {
  const held = Object.entries(a.streams)
    .filter(([, s]) => s.rows > 0)
    .map(([name, s]) => `${PIECE[name as StreamName]} ${s.rows}`);
  const out: string[] = [];
  out.push(
    held.length === 0
      ? `It holds no readings (${fileSize(a.blob.size)}), ${c.keepPosition ? 'with' : 'without'} your position.`
      : `It holds ${clock(a.seconds)} of readings (rows: ${held.join(', ')}), ${fileSize(a.blob.size)}, ${c.keepPosition ? 'with' : 'without'} your position.`,
  );
  const leftOut: string[] = [];
  for (const [name, s] of Object.entries(a.streams)) {
    const what = `${PIECE[name as StreamName]} readings`;
    if (s.damaged) leftOut.push(`${count(s.damaged, 'damaged piece')} of the ${what}`);
    if (s.unreadable) leftOut.push(`${count(s.unreadable, 'piece')} of the ${what} that storage could not give back`);
    if (s.missing) leftOut.push(`${count(s.missing, 'piece')} of the ${what} missing from storage`);
  }
  if (leftOut.length) out.push(`Left out: ${leftOut.join('; ')}.`);
  if (a.storageUnreadable) out.push('Storage could not be read, so only the part not yet saved is in this file.');
  if (c.onlyInMemoryS > 0)
    out.push(
      `Storage is still full: the last ${Math.ceil(c.onlyInMemoryS)} s are only in memory, so save the file now (they go to storage as soon as there is room).`,
    );
  if (c.unfinished) {
    // The lost part runs from where what was saved ends to where the page last noted it.
    out.push(
      c.lost && c.lost.toS > a.seconds
        ? `It was not stopped, and ${clock(a.seconds)}–${clock(c.lost.toS)} never reached storage (it was full), so that part is lost.`
        : `It was not stopped, so whatever came after ${clock(a.seconds)} was not saved.`,
    );
  }
  return out.join(' ');
}
