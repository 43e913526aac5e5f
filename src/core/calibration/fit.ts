/**
 * AN4246's three calibration solvers on a set of raw magnetometer samples (µT, device frame):
 *
 * - 4 parameters: hard iron V and field strength B, soft iron = identity. Linear least squares
 *   |x − V|² = B²  ⇔  x·x = 2V·x + (B² − V·V), solved as (XᵀX)⁻¹XᵀY (the Kasa sphere fit).
 * - 7 parameters: an axis-aligned ellipsoid, diagonal soft iron.
 * - 10 parameters: a full ellipsoid, symmetric soft iron.
 *
 * The ellipsoid fits minimise ‖Xβ‖ with ‖β‖ = 1: β is the eigenvector of XᵀX with the smallest
 * eigenvalue (NXP's fUpdateCalibration7EIG / 10EIG). The soft-iron correction is the
 * symmetric square root of the fitted ellipsoid matrix, normalised to determinant 1, so it
 * adds no rotation and no scale. As NXP does, samples are centred on their mean and scaled by
 * 1/50 µT before the sums are formed, which keeps the 10×10 system well conditioned even with
 * a 400 µT offset.
 *
 * Every solver reports the same geometric fit error: the RMS of (|W⁻¹(x − V)| − B) as a
 * percentage of B, so solvers can be compared on the same samples.
 */
import { argMin, det3, inv3, jacobiEigen, scatter3, sqrtSym3 } from './linalg';

export type Solver = 4 | 7 | 10;

export interface FitResult {
  solver: Solver;
  offsetUt: Float64Array;
  /** W⁻¹, row-major, determinant 1 (identity for the 4-parameter fit). */
  softIron: Float64Array;
  fieldStrengthUt: number;
  fitErrorPercent: number;
  /** Smallest and largest eigenvalue of W⁻¹ (how far from a sphere the fit had to bend). */
  softIronMin: number;
  softIronMax: number;
}

const SCALE_UT = 50;

// Scratch, reused by every call: solving is occasional, but it must not feed the collector.
const mean = new Float64Array(3);
const ata = new Float64Array(100);
const eigVal = new Float64Array(10);
const eigVec = new Float64Array(100);
const row = new Float64Array(10);
const aMat = new Float64Array(9);
const aInv = new Float64Array(9);
const eig3 = new Float64Array(3);

function centre(samples: Float64Array, n: number): void {
  mean[0] = mean[1] = mean[2] = 0;
  for (let i = 0; i < n; i++) {
    mean[0] += samples[3 * i];
    mean[1] += samples[3 * i + 1];
    mean[2] += samples[3 * i + 2];
  }
  mean[0] /= n;
  mean[1] /= n;
  mean[2] /= n;
}

/** RMS of (|W⁻¹(x − V)| − B) / B, percent. */
export function fitErrorPercent(samples: Float64Array, n: number, offsetUt: ArrayLike<number>, softIron: ArrayLike<number>, fieldStrengthUt: number): number {
  let sum = 0;
  const w = softIron;
  for (let i = 0; i < n; i++) {
    const x = samples[3 * i] - offsetUt[0],
      y = samples[3 * i + 1] - offsetUt[1],
      z = samples[3 * i + 2] - offsetUt[2];
    const cx = w[0] * x + w[1] * y + w[2] * z,
      cy = w[3] * x + w[4] * y + w[5] * z,
      cz = w[6] * x + w[7] * y + w[8] * z;
    const d = Math.sqrt(cx * cx + cy * cy + cz * cz) - fieldStrengthUt;
    sum += d * d;
  }
  return (100 * Math.sqrt(sum / n)) / fieldStrengthUt;
}

/** Accumulates XᵀX (upper and lower) of the centred, scaled rows that `makeRow` writes. */
function normalMatrix(samples: Float64Array, n: number, m: number, makeRow: (x: number, y: number, z: number) => void): void {
  ata.fill(0, 0, m * m);
  for (let i = 0; i < n; i++) {
    makeRow((samples[3 * i] - mean[0]) / SCALE_UT, (samples[3 * i + 1] - mean[1]) / SCALE_UT, (samples[3 * i + 2] - mean[2]) / SCALE_UT);
    for (let r = 0; r < m; r++) {
      const vr = row[r];
      for (let c = r; c < m; c++) ata[r * m + c] += vr * row[c];
    }
  }
  for (let r = 0; r < m; r++) for (let c = 0; c < r; c++) ata[r * m + c] = ata[c * m + r];
}

function finish(solver: Solver, samples: Float64Array, n: number, vScaled: ArrayLike<number>, softIron: Float64Array, bScaled: number): FitResult | null {
  if (!Number.isFinite(bScaled) || bScaled <= 0) return null;
  const offsetUt = Float64Array.from([mean[0] + vScaled[0] * SCALE_UT, mean[1] + vScaled[1] * SCALE_UT, mean[2] + vScaled[2] * SCALE_UT]);
  const fieldStrengthUt = bScaled * SCALE_UT;
  if (!offsetUt.every(Number.isFinite)) return null;
  // Eigenvalues of W⁻¹ (symmetric): from its own decomposition.
  for (let i = 0; i < 9; i++) aMat[i] = softIron[i];
  jacobiEigen(aMat, 3, eig3, aInv);
  return {
    solver,
    offsetUt,
    softIron,
    fieldStrengthUt,
    fitErrorPercent: fitErrorPercent(samples, n, offsetUt, softIron, fieldStrengthUt),
    softIronMin: Math.min(eig3[0], eig3[1], eig3[2]),
    softIronMax: Math.max(eig3[0], eig3[1], eig3[2]),
  };
}

/** Solves the 4×4 normal equations by Gaussian elimination with partial pivoting. */
function solve4(m: Float64Array, rhs: Float64Array): boolean {
  const n = 4;
  for (let c = 0; c < n; c++) {
    let p = c;
    for (let r = c + 1; r < n; r++) if (Math.abs(m[r * n + c]) > Math.abs(m[p * n + c])) p = r;
    if (Math.abs(m[p * n + c]) < 1e-12) return false;
    if (p !== c) {
      for (let k = 0; k < n; k++) {
        const t = m[c * n + k];
        m[c * n + k] = m[p * n + k];
        m[p * n + k] = t;
      }
      const t = rhs[c];
      rhs[c] = rhs[p];
      rhs[p] = t;
    }
    for (let r = c + 1; r < n; r++) {
      const f = m[r * n + c] / m[c * n + c];
      for (let k = c; k < n; k++) m[r * n + k] -= f * m[c * n + k];
      rhs[r] -= f * rhs[c];
    }
  }
  for (let r = n - 1; r >= 0; r--) {
    let s = rhs[r];
    for (let k = r + 1; k < n; k++) s -= m[r * n + k] * rhs[k];
    rhs[r] = s / m[r * n + r];
  }
  return true;
}

const xty = new Float64Array(4);

export function fit4(samples: Float64Array, n: number): FitResult | null {
  if (n < 4) return null;
  centre(samples, n);
  xty.fill(0);
  normalMatrix(samples, n, 4, (x, y, z) => {
    row[0] = x;
    row[1] = y;
    row[2] = z;
    row[3] = 1;
    const yy = x * x + y * y + z * z;
    xty[0] += x * yy;
    xty[1] += y * yy;
    xty[2] += z * yy;
    xty[3] += yy;
  });
  if (!solve4(ata, xty)) return null;
  const v = [xty[0] / 2, xty[1] / 2, xty[2] / 2];
  const b2 = xty[3] + v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  return finish(4, samples, n, v, Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]), Math.sqrt(b2));
}

function smallestEigenvector(m: number): Float64Array {
  jacobiEigen(ata, m, eigVal, eigVec);
  const k = argMin(eigVal, m);
  const beta = new Float64Array(m);
  for (let i = 0; i < m; i++) beta[i] = eigVec[i * m + k];
  return beta;
}

export function fit7(samples: Float64Array, n: number): FitResult | null {
  if (n < 7) return null;
  centre(samples, n);
  normalMatrix(samples, n, 7, (x, y, z) => {
    row[0] = x * x;
    row[1] = y * y;
    row[2] = z * z;
    row[3] = x;
    row[4] = y;
    row[5] = z;
    row[6] = 1;
  });
  const beta = smallestEigenvector(7);
  if (beta[0] * beta[1] * beta[2] < 0) for (let i = 0; i < 7; i++) beta[i] = -beta[i];
  if (!(beta[0] > 0 && beta[1] > 0 && beta[2] > 0)) return null; // not an ellipsoid
  const v = [-beta[3] / (2 * beta[0]), -beta[4] / (2 * beta[1]), -beta[5] / (2 * beta[2])];
  const b2 = beta[0] * v[0] * v[0] + beta[1] * v[1] * v[1] + beta[2] * v[2] * v[2] - beta[6];
  const s = Math.cbrt(beta[0] * beta[1] * beta[2]);
  if (!(b2 > 0) || !(s > 0)) return null;
  const w = Float64Array.from([Math.sqrt(beta[0] / s), 0, 0, 0, Math.sqrt(beta[1] / s), 0, 0, 0, Math.sqrt(beta[2] / s)]);
  return finish(7, samples, n, v, w, Math.sqrt(b2 / s));
}

export function fit10(samples: Float64Array, n: number): FitResult | null {
  if (n < 10) return null;
  centre(samples, n);
  normalMatrix(samples, n, 10, (x, y, z) => {
    row[0] = x * x;
    row[1] = 2 * x * y;
    row[2] = 2 * x * z;
    row[3] = y * y;
    row[4] = 2 * y * z;
    row[5] = z * z;
    row[6] = x;
    row[7] = y;
    row[8] = z;
    row[9] = 1;
  });
  const beta = smallestEigenvector(10);
  const a = aMat;
  a[0] = beta[0];
  a[1] = beta[1];
  a[2] = beta[2];
  a[3] = beta[1];
  a[4] = beta[3];
  a[5] = beta[4];
  a[6] = beta[2];
  a[7] = beta[4];
  a[8] = beta[5];
  if (det3(a) < 0) {
    for (let i = 0; i < 10; i++) beta[i] = -beta[i];
    for (let i = 0; i < 9; i++) a[i] = -a[i];
  }
  const d = det3(a);
  if (!(d > 0) || !inv3(aInv, a)) return null;
  const bx = beta[6],
    by = beta[7],
    bz = beta[8];
  const v = [
    -0.5 * (aInv[0] * bx + aInv[1] * by + aInv[2] * bz),
    -0.5 * (aInv[3] * bx + aInv[4] * by + aInv[5] * bz),
    -0.5 * (aInv[6] * bx + aInv[7] * by + aInv[8] * bz),
  ];
  const av = [a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2], a[6] * v[0] + a[7] * v[1] + a[8] * v[2]];
  const b2 = v[0] * av[0] + v[1] * av[1] + v[2] * av[2] - beta[9];
  const s = Math.cbrt(d);
  if (!(b2 > 0)) return null;
  const scaled = Float64Array.from(a, (x) => x / s);
  const w = new Float64Array(9);
  if (!sqrtSym3(w, scaled)) return null; // not positive definite: not an ellipsoid
  return finish(10, samples, n, v, w, Math.sqrt(b2 / s));
}

/** Solves with the named solver. */
export function fit(solver: Solver, samples: Float64Array, n: number): FitResult | null {
  return solver === 10 ? fit10(samples, n) : solver === 7 ? fit7(samples, n) : fit4(samples, n);
}

/**
 * How well a calibration's shape fits these samples, whatever the place's field strength: the
 * fit error with the strength refitted to them (the mean of |W⁻¹(x − V)|). The strength belongs
 * to the place (a room reads 10-20 % off the model), the offset and soft iron to the phone, so a
 * kept calibration is judged by its shape; scored with its own old strength it would look wrong
 * in every room but the one it was made in.
 */
export function shapeErrorPercent(samples: Float64Array, n: number, offsetUt: ArrayLike<number>, softIron: ArrayLike<number>): number {
  if (n < 1) return Infinity;
  let sum = 0;
  const w = softIron;
  for (let i = 0; i < n; i++) {
    const x = samples[3 * i] - offsetUt[0],
      y = samples[3 * i + 1] - offsetUt[1],
      z = samples[3 * i + 2] - offsetUt[2];
    sum += Math.sqrt((w[0] * x + w[1] * y + w[2] * z) ** 2 + (w[3] * x + w[4] * y + w[5] * z) ** 2 + (w[6] * x + w[7] * y + w[8] * z) ** 2);
  }
  return fitErrorPercent(samples, n, offsetUt, softIron, sum / n);
}

let correctedBuf = new Float64Array(3 * 400);
const m4 = new Float64Array(16),
  r4 = new Float64Array(4);
const covM = new Float64Array(9),
  covMean = new Float64Array(3),
  covVals = new Float64Array(3),
  covVecs = new Float64Array(9);
const lsA = new Float64Array(9),
  lsB = new Float64Array(3),
  lsX = new Float64Array(3),
  lsInv = new Float64Array(9);
const wFwd = new Float64Array(9);

/**
 * A new offset for a calibration whose soft iron is kept: the sphere through the samples after
 * the soft-iron correction, W⁻¹x = W⁻¹V + b with |b| = B. From samples that lie near a plane (a
 * phone turned only about the vertical, as a walker holding it does) only the offset's part in
 * that plane is found, and its part along the plane's normal is kept from `priorOffsetUt`: a
 * hard iron that moved since the calibration was made is caught from partial coverage, without
 * guessing what the samples cannot show. Null when the samples cannot support it.
 */
export function fitOffset(
  samples: Float64Array,
  n: number,
  softIron: ArrayLike<number>,
  priorOffsetUt: ArrayLike<number>,
  minSpreadRatio: number,
): FitResult | null {
  if (n < 10 || !inv3(wFwd, softIron)) return null;
  if (correctedBuf.length < 3 * n) correctedBuf = new Float64Array(3 * Math.max(n, 64));
  const u = correctedBuf,
    w = softIron;
  for (let i = 0; i < n; i++) {
    const x = samples[3 * i],
      y = samples[3 * i + 1],
      z = samples[3 * i + 2];
    u[3 * i] = w[0] * x + w[1] * y + w[2] * z;
    u[3 * i + 1] = w[3] * x + w[4] * y + w[5] * z;
    u[3 * i + 2] = w[6] * x + w[7] * y + w[8] * z;
  }
  scatter3(covM, covMean, u, n);
  const mx = covMean[0],
    my = covMean[1],
    mz = covMean[2];
  jacobiEigen(covM, 3, covVals, covVecs);
  const lo = argMin(covVals, 3);
  const hi = Math.max(covVals[0], covVals[1], covVals[2]);
  // The centre in corrected units, c = W⁻¹V; its prior from the calibration kept.
  const p = priorOffsetUt;
  const pc0 = w[0] * p[0] + w[1] * p[1] + w[2] * p[2],
    pc1 = w[3] * p[0] + w[4] * p[1] + w[5] * p[2],
    pc2 = w[6] * p[0] + w[7] * p[1] + w[8] * p[2];
  let c0: number, c1: number, c2: number, radius: number;
  if (hi > 0 && covVals[lo] / hi >= minSpreadRatio) {
    // Diverse enough for the whole sphere: |u − c|² = B², linear in (c, B² − |c|²).
    m4.fill(0);
    r4.fill(0);
    for (let i = 0; i < n; i++) {
      row[0] = (u[3 * i] - mx) / SCALE_UT;
      row[1] = (u[3 * i + 1] - my) / SCALE_UT;
      row[2] = (u[3 * i + 2] - mz) / SCALE_UT;
      row[3] = 1;
      const yy = row[0] * row[0] + row[1] * row[1] + row[2] * row[2];
      for (let j = 0; j < 4; j++) {
        r4[j] += row[j] * yy;
        for (let k = 0; k < 4; k++) m4[j * 4 + k] += row[j] * row[k];
      }
    }
    if (!solve4(m4, r4)) return null;
    c0 = mx + (r4[0] / 2) * SCALE_UT;
    c1 = my + (r4[1] / 2) * SCALE_UT;
    c2 = mz + (r4[2] / 2) * SCALE_UT;
    radius = Math.sqrt(r4[3] + (r4[0] * r4[0] + r4[1] * r4[1] + r4[2] * r4[2]) / 4) * SCALE_UT;
  } else {
    // Near a plane: a circle in it, the centre's normal component kept from the prior.
    const nx = covVecs[lo],
      ny = covVecs[3 + lo],
      nz = covVecs[6 + lo];
    const e1 = lo === 0 ? 1 : 0,
      e2 = lo === 2 ? 1 : 2;
    const ax = covVecs[e1],
      ay = covVecs[3 + e1],
      az = covVecs[6 + e1];
    const bx = covVecs[e2],
      by = covVecs[3 + e2],
      bz = covVecs[6 + e2];
    const gamma = pc0 * nx + pc1 * ny + pc2 * nz;
    // (p1 − α)² + (p2 − β)² + (w − γ)² = B²  ⇒  p1² + p2² + (w − γ)² = 2αp1 + 2βp2 + k.
    lsA.fill(0);
    lsB.fill(0);
    for (let i = 0; i < n; i++) {
      const x = u[3 * i] - mx,
        y = u[3 * i + 1] - my,
        z = u[3 * i + 2] - mz;
      const p1 = (x * ax + y * ay + z * az) / SCALE_UT,
        p2 = (x * bx + y * by + z * bz) / SCALE_UT;
      const wn = (u[3 * i] * nx + u[3 * i + 1] * ny + u[3 * i + 2] * nz - gamma) / SCALE_UT;
      const yy = p1 * p1 + p2 * p2 + wn * wn;
      const r0 = 2 * p1,
        r1 = 2 * p2,
        r2 = 1;
      lsA[0] += r0 * r0;
      lsA[1] += r0 * r1;
      lsA[2] += r0 * r2;
      lsA[4] += r1 * r1;
      lsA[5] += r1 * r2;
      lsA[8] += r2 * r2;
      lsB[0] += r0 * yy;
      lsB[1] += r1 * yy;
      lsB[2] += r2 * yy;
    }
    lsA[3] = lsA[1];
    lsA[6] = lsA[2];
    lsA[7] = lsA[5];
    if (!inv3(lsInv, lsA)) return null;
    for (let j = 0; j < 3; j++) lsX[j] = lsInv[j * 3] * lsB[0] + lsInv[j * 3 + 1] * lsB[1] + lsInv[j * 3 + 2] * lsB[2];
    const alpha = lsX[0],
      beta = lsX[1];
    const r2 = lsX[2] + alpha * alpha + beta * beta;
    if (!(r2 > 0)) return null;
    radius = Math.sqrt(r2) * SCALE_UT;
    const meanN = mx * nx + my * ny + mz * nz;
    // c = mean's in-plane part + (α, β) in the plane, and γ along the normal.
    c0 = mx - meanN * nx + alpha * SCALE_UT * ax + beta * SCALE_UT * bx + gamma * nx;
    c1 = my - meanN * ny + alpha * SCALE_UT * ay + beta * SCALE_UT * by + gamma * ny;
    c2 = mz - meanN * nz + alpha * SCALE_UT * az + beta * SCALE_UT * bz + gamma * nz;
  }
  if (!Number.isFinite(c0 + c1 + c2 + radius) || !(radius > 0)) return null;
  // V = W·c
  const offsetUt = Float64Array.from([
    wFwd[0] * c0 + wFwd[1] * c1 + wFwd[2] * c2,
    wFwd[3] * c0 + wFwd[4] * c1 + wFwd[5] * c2,
    wFwd[6] * c0 + wFwd[7] * c1 + wFwd[8] * c2,
  ]);
  const soft = Float64Array.from(softIron);
  for (let i = 0; i < 9; i++) aMat[i] = soft[i];
  jacobiEigen(aMat, 3, eig3, aInv);
  return {
    solver: 4,
    offsetUt,
    softIron: soft,
    fieldStrengthUt: radius,
    fitErrorPercent: fitErrorPercent(samples, n, offsetUt, soft, radius),
    softIronMin: Math.min(eig3[0], eig3[1], eig3[2]),
    softIronMax: Math.max(eig3[0], eig3[1], eig3[2]),
  };
}
