/**
 * The small dense linear algebra the calibration solvers need, on row-major Float64Arrays:
 * a cyclic Jacobi eigen-solver for symmetric matrices (n ≤ 10, as NXP's eigencompute10),
 * 3×3 determinant and inverse, and the symmetric square root. Nothing here allocates.
 */

/**
 * Eigen-decomposition of the symmetric n×n matrix `a` (destroyed): eigenvalues into
 * `values` (n), eigenvectors as the columns of `vectors` (n×n, row-major). Returns the
 * number of sweeps used.
 */
export function jacobiEigen(a: Float64Array, n: number, values: Float64Array, vectors: Float64Array, maxSweeps = 50): number {
  for (let i = 0; i < n * n; i++) vectors[i] = 0;
  for (let i = 0; i < n; i++) vectors[i * n + i] = 1;
  let sweep = 0;
  for (; sweep < maxSweeps; sweep++) {
    let off = 0,
      diag = 0;
    for (let p = 0; p < n; p++) {
      diag += a[p * n + p] * a[p * n + p];
      for (let q = p + 1; q < n; q++) off += a[p * n + q] * a[p * n + q];
    }
    if (off <= 1e-30 * Math.max(diag, 1e-300)) break;
    for (let p = 0; p < n - 1; p++) {
      for (let q = p + 1; q < n; q++) {
        const apq = a[p * n + q];
        if (apq === 0) continue;
        const app = a[p * n + p],
          aqq = a[q * n + q];
        const theta = (aqq - app) / (2 * apq);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1),
          s = t * c;
        for (let k = 0; k < n; k++) {
          const akp = a[k * n + p],
            akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (let k = 0; k < n; k++) {
          const apk = a[p * n + k],
            aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        for (let k = 0; k < n; k++) {
          const vkp = vectors[k * n + p],
            vkq = vectors[k * n + q];
          vectors[k * n + p] = c * vkp - s * vkq;
          vectors[k * n + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (let i = 0; i < n; i++) values[i] = a[i * n + i];
  return sweep;
}

/** Index of the smallest of the first n values. */
/**
 * The mean (into `meanOut`, 3) and the covariance's sum of squares (into `covOut`, 3×3 row-major,
 * symmetric, not divided by n) of `n` 3-vectors packed in `samples`. Eigenvalue ratios, the only
 * use, do not need the 1/n.
 */
export function scatter3(covOut: Float64Array, meanOut: Float64Array, samples: ArrayLike<number>, n: number): void {
  let mx = 0,
    my = 0,
    mz = 0;
  for (let i = 0; i < n; i++) {
    mx += samples[3 * i];
    my += samples[3 * i + 1];
    mz += samples[3 * i + 2];
  }
  mx /= n;
  my /= n;
  mz /= n;
  covOut.fill(0);
  for (let i = 0; i < n; i++) {
    const x = samples[3 * i] - mx,
      y = samples[3 * i + 1] - my,
      z = samples[3 * i + 2] - mz;
    covOut[0] += x * x;
    covOut[1] += x * y;
    covOut[2] += x * z;
    covOut[4] += y * y;
    covOut[5] += y * z;
    covOut[8] += z * z;
  }
  covOut[3] = covOut[1];
  covOut[6] = covOut[2];
  covOut[7] = covOut[5];
  meanOut[0] = mx;
  meanOut[1] = my;
  meanOut[2] = mz;
}

export function argMin(values: Float64Array, n: number): number {
  let k = 0;
  for (let i = 1; i < n; i++) if (values[i] < values[k]) k = i;
  return k;
}

export function det3(m: ArrayLike<number>): number {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

/** out = m⁻¹; returns false (out untouched) when m is singular. */
export function inv3(out: Float64Array, m: ArrayLike<number>): boolean {
  const d = det3(m);
  if (!Number.isFinite(d) || Math.abs(d) < 1e-300) return false;
  const i = 1 / d;
  const [a, b, c, e, f, g, h, k, l] = [m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]];
  out[0] = (f * l - g * k) * i;
  out[1] = (c * k - b * l) * i;
  out[2] = (b * g - c * f) * i;
  out[3] = (g * h - e * l) * i;
  out[4] = (a * l - c * h) * i;
  out[5] = (c * e - a * g) * i;
  out[6] = (e * k - f * h) * i;
  out[7] = (b * h - a * k) * i;
  out[8] = (a * f - b * e) * i;
  return true;
}

const sqrtScratch = { a: new Float64Array(9), v: new Float64Array(3), q: new Float64Array(9) };

/**
 * out = m^½ for a symmetric positive-definite 3×3 m (Q·diag(√λ)·Qᵀ), so the square root adds
 * no rotation. Writes the eigenvalues of m into `eigenvaluesOut` when given. Returns false
 * when m is not positive definite.
 */
export function sqrtSym3(out: Float64Array, m: ArrayLike<number>, eigenvaluesOut?: Float64Array): boolean {
  const { a, v, q } = sqrtScratch;
  for (let i = 0; i < 9; i++) a[i] = m[i];
  jacobiEigen(a, 3, v, q);
  if (eigenvaluesOut) {
    eigenvaluesOut[0] = v[0];
    eigenvaluesOut[1] = v[1];
    eigenvaluesOut[2] = v[2];
  }
  if (!(v[0] > 0 && v[1] > 0 && v[2] > 0)) return false;
  const r0 = Math.sqrt(v[0]),
    r1 = Math.sqrt(v[1]),
    r2 = Math.sqrt(v[2]);
  for (let i = 0; i < 3; i++) {
    for (let j = 0; j < 3; j++) {
      out[i * 3 + j] = q[i * 3] * r0 * q[j * 3] + q[i * 3 + 1] * r1 * q[j * 3 + 1] + q[i * 3 + 2] * r2 * q[j * 3 + 2];
    }
  }
  return true;
}
