/**
 * A number rounded to a few decimals, written as JSON's bytes straight into a buffer: exactly the
 * text `JSON.stringify(Math.round(v * 10 ** digits) / 10 ** digits)` gives (`null` for NaN and
 * ±Infinity), without making a string. The replay writes three or four such numbers per line,
 * and turning each into a string first cost a tenth of its time and much of its garbage.
 *
 * Why the digits of the rounded integer are the shortest form JavaScript prints: the quotient
 * r / 10^d is the double nearest the decimal D = r·10^-d, so D reads back as it. A shorter
 * decimal is a multiple of 10^-(d-1) that D, whose last digit is not 0, is not, so it lies at
 * least 10^-d from D; while the doubles there are spaced closer than 10^-d (|r| < 2^50 keeps
 * them so for every d from 0 to 6), no shorter decimal reads back as the same double, and none of
 * the same length but D does. Bigger values, never a heading, take JavaScript's own printer.
 */

/** Past this |r| the doubles near r / 10^d may be spaced wider than 10^-d: JavaScript prints those. */
const EXACT_LIMIT = 2 ** 50;
const MINUS = 0x2d,
  DOT = 0x2e,
  ZERO = 0x30;
const POW10 = [1, 10, 100, 1000, 10_000, 100_000, 1_000_000];

/** Room one number can take in the buffer, bytes (the longest JavaScript prints, `-1.2345678901234567e-100`, is 24). */
export const MAX_DECIMAL_BYTES = 32;

/** Writes ASCII text at `pos` (the caller has made room); returns the position after it. */
function writeAsciiAt(buf: Uint8Array, pos: number, text: string): number {
  for (let i = 0; i < text.length; i++) buf[pos++] = text.charCodeAt(i);
  return pos;
}

/** Writes the digits of a whole number 0 ≤ n < 2^53 at `pos`, at least `width` of them (zeros in front); returns the position after. */
function writeDigits(buf: Uint8Array, pos: number, n: number, width: number): number {
  let count = 1;
  for (let p = 10; p <= n; p *= 10) count++;
  if (count < width) count = width;
  const end = pos + count;
  let i = end - 1;
  // Above 2^31 in doubles; then in 32-bit integers, which the compiler keeps out of floating point.
  for (; n > 0x7fffffff; i--) {
    const digit = n % 10;
    buf[i] = ZERO + digit;
    n = (n - digit) / 10;
  }
  for (let k = n | 0; i >= pos; i--) {
    const next = (k / 10) | 0;
    buf[i] = ZERO + (k - next * 10);
    k = next;
  }
  return end;
}

/**
 * Writes `v` rounded to `digits` decimals (0 to 6; the replay uses 2 and 3) at `pos` in `buf`,
 * which has MAX_DECIMAL_BYTES of room there; returns the position after the number.
 */
export function writeRoundedDecimal(buf: Uint8Array, pos: number, v: number, digits: number): number {
  if (!Number.isFinite(v)) return writeAsciiAt(buf, pos, 'null');
  const scale = POW10[digits];
  let r = Math.round(v * scale);
  if (!(Math.abs(r) < EXACT_LIMIT)) return writeAsciiAt(buf, pos, String(r / scale));
  if (r === 0) {
    buf[pos] = ZERO;
    return pos + 1;
  } // −0 too: JSON has no negative zero
  if (r < 0) {
    buf[pos++] = MINUS;
    r = -r;
  }
  // Whole part and decimals by a division, not `%` (a floating-point remainder is a slow library
  // call): r / 10^d is within 10^-d of the next whole number at worst, more than its rounding
  // error below 2^50, so the floor is exact; the decimals, below 10^6, are then 32-bit integers.
  const whole = Math.floor(r / scale);
  let frac = (r - whole * scale) | 0;
  pos = writeDigits(buf, pos, whole, 1);
  if (frac === 0) return pos;
  // The decimals without their trailing zeros (0.250 is printed 0.25).
  let width = digits;
  while (frac % 10 === 0) {
    frac = (frac / 10) | 0;
    width--;
  }
  buf[pos++] = DOT;
  return writeDigits(buf, pos, frac, width);
}
