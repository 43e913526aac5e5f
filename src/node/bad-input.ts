/** Bad input met by the Node host (a file, an option): exit 2 with one line, as the contract says. */
import { InputError } from '../core';

export class BadInput extends InputError {}

/** A file-system error as one line: the path, what went wrong in words, and the code. */
export function fileProblem(file: string, e: unknown, doing = 'cannot read'): BadInput {
  const err = e as NodeJS.ErrnoException;
  const words: Record<string, string> = {
    ENOENT: 'no such file or directory',
    EACCES: 'permission denied',
    EISDIR: 'is a directory',
    ENOTDIR: 'a part of the path is not a directory',
    EPERM: 'not permitted',
    ENOSPC: 'no space left on the device',
    EROFS: 'read-only file system',
    EMFILE: 'too many open files',
    EIO: 'input/output error',
  };
  const code = typeof err?.code === 'string' ? err.code : '';
  return new BadInput(`${file}: ${doing} (${words[code] ? `${words[code]}, ${code}` : code || String(err?.message ?? e)})`);
}

/** Whether `e` is an error from the file system (it carries a syscall and an errno code). */
export function isFileSystemError(e: unknown): e is NodeJS.ErrnoException {
  return e instanceof Error && typeof (e as NodeJS.ErrnoException).code === 'string' && typeof (e as NodeJS.ErrnoException).syscall === 'string';
}

export { escapeForMessage as printable } from '../core';
