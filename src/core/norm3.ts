/**
 * The length of a 3-vector, as Math.hypot computes it in V8 (scaled by the largest part, the
 * third square compensated for the rounding of the first two's sum): the same double, bit for
 * bit, but inlined where it is called. Math.hypot itself is a call into the engine that boxes
 * its answer, on every reading.
 */
export function norm3(x: number, y: number, z: number): number {
  const a = Math.abs(x),
    b = Math.abs(y),
    c = Math.abs(z);
  if (a === Infinity || b === Infinity || c === Infinity) return Infinity;
  const max = Math.max(a, b, c);
  if (Number.isNaN(max)) return NaN;
  if (max === 0) return 0;
  const pa = (a / max) * (a / max),
    pb = (b / max) * (b / max);
  const compensation = pa + pb - pa - pb;
  const pc = (c / max) * (c / max) - compensation;
  return Math.sqrt(pa + pb + pc) * max;
}
