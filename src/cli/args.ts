/**
 * A small argument parser for the contract's options. node:util's parseArgs refuses option
 * values that start with a dash, and `--lon -71.35` is how a western longitude is written.
 */
import { InputError } from '../core';

export interface ArgSpec {
  [name: string]: 'string' | 'boolean';
}

export class ArgError extends InputError {}

export function parseCliArgs(args: string[], spec: ArgSpec): { values: Record<string, string | boolean | undefined>; positionals: string[] } {
  const values: Record<string, string | boolean | undefined> = {};
  const positionals: string[] = [];
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    if (a === '--') {
      positionals.push(...args.slice(i + 1));
      break;
    }
    if (!a.startsWith('--')) {
      positionals.push(a);
      continue;
    }
    const eq = a.indexOf('=');
    const name = a.slice(2, eq < 0 ? undefined : eq);
    const kind = spec[name];
    if (!kind) throw new ArgError(`unknown option --${name}`);
    // Which of two values was meant cannot be known: neither is taken.
    if (name in values) throw new ArgError(`--${name} is given more than once`);
    if (kind === 'boolean') {
      if (eq >= 0) throw new ArgError(`--${name} takes no value`);
      values[name] = true;
    } else if (eq >= 0) {
      values[name] = a.slice(eq + 1);
    } else {
      if (i + 1 >= args.length) throw new ArgError(`--${name} needs a value`);
      values[name] = args[++i];
    }
  }
  return { values, positionals };
}

/** A plain decimal as people write coordinates: `-71.35`, `60`, `.5`; no hex, exponent, `Infinity` or blanks. */
const PLAIN_DECIMAL = /^[+-]?(?:\d+(?:\.\d*)?|\.\d+)$/;

/**
 * An option's number, refused unless a plain decimal within [min, max]. `Number()` alone takes
 * `0x10`, `1e300` and `  7 `, none of which anyone means as a coordinate.
 */
export function plainDecimal(name: string, what: string, text: unknown, min: number, max: number): number {
  if (typeof text !== 'string' || !PLAIN_DECIMAL.test(text))
    throw new ArgError(`${name} must be a number written as a plain decimal (like -71.35), got ${JSON.stringify(text)}`);
  const v = Number(text);
  if (!(v >= min && v <= max)) throw new ArgError(`${name} must be ${what} in [${min}, ${max}], got ${text}`);
  return v;
}
