/**
 * Buffered, synchronous stdout: bytes gathered in one 64 KiB buffer and written when it is full,
 * instead of a string per line joined and converted. Text goes in with `write` (UTF-8); the
 * replay's lines are written as bytes straight into the buffer (`room`, then `pos`; `view` for words).
 */
import { writeSync } from 'node:fs';

const CAPACITY = 65536;
/** UTF-8 takes at most 3 bytes per UTF-16 unit (a surrogate pair, 2 units, takes 4). */
const MAX_UTF8_PER_UNIT = 3;

export class StdoutWriter {
  private readonly buf = Buffer.allocUnsafe(CAPACITY);
  /** The same bytes, for writing four at a time. */
  readonly view = new DataView(this.buf.buffer, this.buf.byteOffset, CAPACITY);
  /** Where the bytes go: stdout, or a file a test reads back. */
  private readonly fd: number;
  /** Where the next byte goes in the buffer `room` returns; whoever writes there moves it on. */
  pos = 0;

  constructor(fd = 1) {
    this.fd = fd;
  }

  /** Any text, as UTF-8. */
  write(text: string): void {
    if (text.length * MAX_UTF8_PER_UNIT > CAPACITY - this.pos) {
      this.flush();
      if (text.length * MAX_UTF8_PER_UNIT > CAPACITY) {
        this.out(Buffer.from(text, 'utf8'));
        return;
      }
    }
    this.pos += this.buf.write(text, this.pos, 'utf8');
  }

  /** The buffer, with at least `bytes` (at most 64 KiB) free from `pos` on. */
  room(bytes: number): Uint8Array {
    if (bytes > CAPACITY - this.pos) this.flush();
    return this.buf;
  }

  flush(): void {
    if (this.pos === 0) return;
    const n = this.pos;
    this.pos = 0;
    this.out(this.buf.subarray(0, n));
  }

  private out(bytes: Buffer): void {
    let buf = bytes;
    while (buf.length > 0) {
      try {
        const n = writeSync(this.fd, buf);
        buf = buf.subarray(n);
      } catch (e) {
        const code = (e as NodeJS.ErrnoException).code;
        if (code === 'EAGAIN') continue; // a non-blocking pipe that is full: try again
        if (code === 'EPIPE') process.exit(0); // the reader went away (| head): nothing more to say
        throw e;
      }
    }
  }
}
