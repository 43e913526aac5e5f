/**
 * Reading a file whole, but never more of it than a limit: the size is checked before reading
 * when the file says it (a regular file), and counted while reading when it cannot (a pipe,
 * /dev/zero), so a hostile path costs at most the limit, not the machine's memory.
 */
import { closeSync, fstatSync, openSync, readSync } from 'node:fs';
import { BadInput, fileProblem } from './bad-input';

/** Bytes as people read them: "600 MB", "16 KB". */
export function sizeText(bytes: number): string {
  if (bytes >= 1e6) return `${(bytes / 1e6).toFixed(bytes >= 1e7 ? 0 : 1)} MB`;
  if (bytes >= 1e3) return `${(bytes / 1e3).toFixed(bytes >= 1e4 ? 0 : 1)} KB`;
  return `${bytes} bytes`;
}

/**
 * The file's bytes, at most `maxBytes` of them; `what` names the kind of file in the message
 * ("a trace", "a calibration"). `firstLook`, given the first bytes read, may refuse at once
 * (by returning why), so a file that is plainly not of its kind is not read to the end.
 */
export function readCapped(file: string, maxBytes: number, what: string, firstLook?: (head: Buffer) => string | null): Buffer {
  let fd: number;
  try {
    fd = openSync(file, 'r');
  } catch (e) {
    throw fileProblem(file, e);
  }
  try {
    const st = fstatSync(fd);
    if (st.isDirectory()) throw new BadInput(`${file}: is a directory, not ${what}`);
    if (st.isFile() && st.size > maxBytes) throw new BadInput(`${file}: ${sizeText(st.size)} is too large for ${what} (at most ${sizeText(maxBytes)})`);
    const chunks: Buffer[] = [];
    let total = 0,
      looked = false;
    // A regular file is read in one piece of its size (plus one byte, to see it did not grow).
    const chunkBytes = st.isFile() ? Math.min(st.size + 1, maxBytes + 1) : Math.min(1 << 20, maxBytes + 1);
    for (;;) {
      const buf = Buffer.allocUnsafe(chunkBytes);
      let filled = 0,
        n = 0;
      do {
        try {
          n = readSync(fd, buf, filled, buf.length - filled, null);
        } catch (e) {
          throw fileProblem(file, e);
        }
        filled += n;
      } while (n > 0 && filled < buf.length);
      if (filled > 0) {
        chunks.push(filled === buf.length ? buf : buf.subarray(0, filled));
        total += filled;
      }
      if (!looked && firstLook && (total >= 16 || n === 0)) {
        looked = true;
        const why = firstLook(chunks.length === 1 ? chunks[0] : Buffer.concat(chunks));
        if (why) throw new BadInput(`${file}: ${why}`);
      }
      if (total > maxBytes) throw new BadInput(`${file}: more than ${sizeText(maxBytes)}, too large for ${what}`);
      if (n === 0) break;
    }
    return chunks.length === 1 ? chunks[0] : Buffer.concat(chunks, total);
  } finally {
    closeSync(fd);
  }
}
