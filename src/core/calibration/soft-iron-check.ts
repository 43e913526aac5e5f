/**
 * Whether a soft-iron matrix W⁻¹ can be a phone's correction at all. A real one undoes a mild
 * stretching of the field by the phone's own metal: symmetric, positive definite, close to a
 * scaled identity. A singular matrix flattens the field onto a plane or a line, one with a
 * negative eigenvalue mirrors it, a badly conditioned one squashes it: each turns the heading
 * by tens of degrees while the fit error still looks small, so they are refused where a
 * calibration enters (a file, an import, the phone's storage), never used.
 */
import { jacobiEigen } from './linalg';

/**
 * Largest over smallest eigenvalue. The app's own solver accepts eigenvalues in [0.6, 1.6] at
 * determinant 1 (a ratio of 2.7); other tools' fits are allowed somewhat more, not a squash.
 */
export const MAX_SOFT_IRON_CONDITION = 4;
/** A determinant outside this range scales the field's strength by more than 1.6× (∛4) either way. */
export const SOFT_IRON_DETERMINANT_RANGE: readonly [number, number] = [0.25, 4];

const a = new Float64Array(9),
  values = new Float64Array(3),
  vectors = new Float64Array(9);

/** Why the row-major symmetric 3×3 `w` is no soft-iron correction, or null when it can be one. */
export function softIronProblem(w: ArrayLike<number>): string | null {
  for (let i = 0; i < 9; i++) a[i] = w[i];
  jacobiEigen(a, 3, values, vectors);
  const lo = Math.min(values[0], values[1], values[2]),
    hi = Math.max(values[0], values[1], values[2]);
  const shown = `eigenvalues ${[values[0], values[1], values[2]].map((v) => Number(v.toPrecision(3))).join(', ')}`;
  if (!(lo > 1e-9)) {
    return `softIron must be positive definite (${shown}): a singular or mirroring matrix would flatten or mirror the field, not correct it`;
  }
  const condition = hi / lo;
  if (condition > MAX_SOFT_IRON_CONDITION) {
    return `softIron stretches one axis ${condition.toPrecision(3)}× more than another (${shown}); a phone's correction stays within ${MAX_SOFT_IRON_CONDITION}×`;
  }
  const det = values[0] * values[1] * values[2];
  const [dMin, dMax] = SOFT_IRON_DETERMINANT_RANGE;
  if (det < dMin || det > dMax) {
    return `softIron has determinant ${det.toPrecision(3)}, outside [${dMin}, ${dMax}]: it would rescale the field, not correct its shape`;
  }
  return null;
}
