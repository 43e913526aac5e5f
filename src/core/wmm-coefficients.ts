/**
 * World Magnetic Model coefficients: parsing NOAA's `.COF` text, and the package's JSON form.
 * The text is passed in, so this file stays pure (the worker bundles it, Node reads it).
 */
import { InputError } from './input-error';

/** One model: Schmidt semi-normalised Gauss coefficients in nT (and nT/year), index n(n+1)/2 + m. */
export interface WmmCoefficients {
  name: string;
  /** Decimal year of the model's epoch, e.g. 2025.0. */
  epoch: number;
  /** First decimal year the model is valid for (inclusive). */
  validFromYear: number;
  /** Last decimal year, exclusive (epoch + 5 for the WMM). */
  validUntilYear: number;
  nMax: number;
  g: number[];
  h: number[];
  dg: number[];
  dh: number[];
}

export class WmmParseError extends InputError {}

/**
 * Parses a NOAA `WMM.COF` file: a header `epoch name date`, then rows `n m g h dg dh`, ended by
 * a line of 9s. Throws WmmParseError naming the line on anything else.
 */
export function parseCof(text: string, validYears = 5): WmmCoefficients {
  const lines = text.split(/\r?\n/);
  const header = lines[0]?.trim().split(/\s+/) ?? [];
  const epoch = Number(header[0]);
  if (!Number.isFinite(epoch) || header.length < 2) {
    throw new WmmParseError(`COF line 1: expected "epoch name date", got "${lines[0] ?? ''}"`);
  }
  const name = header[1];
  let nMax = 0;
  const rows: number[][] = [];
  let ended = false;
  for (let i = 1; i < lines.length; i++) {
    const line = lines[i].trim();
    if (line === '') continue;
    if (/^9{6,}/.test(line)) {
      ended = true;
      break;
    }
    const f = line.split(/\s+/).map(Number);
    if (f.length !== 6 || f.some((v) => !Number.isFinite(v))) {
      throw new WmmParseError(`COF line ${i + 1}: expected "n m g h dg dh", got "${line}"`);
    }
    const [n, m] = f;
    if (!Number.isInteger(n) || !Number.isInteger(m) || n < 1 || m < 0 || m > n) {
      throw new WmmParseError(`COF line ${i + 1}: bad degree/order ${n} ${m}`);
    }
    nMax = Math.max(nMax, n);
    rows.push(f);
  }
  if (!ended) throw new WmmParseError('COF: missing the closing line of 9s');
  const size = (nMax * (nMax + 1)) / 2 + nMax + 1;
  const g = new Array<number>(size).fill(0),
    h = new Array<number>(size).fill(0);
  const dg = new Array<number>(size).fill(0),
    dh = new Array<number>(size).fill(0);
  for (const [n, m, gv, hv, dgv, dhv] of rows) {
    const i = (n * (n + 1)) / 2 + m;
    g[i] = gv;
    h[i] = hv;
    dg[i] = dgv;
    dh[i] = dhv;
  }
  if (rows.length !== (nMax * (nMax + 3)) / 2) {
    throw new WmmParseError(`COF: expected ${(nMax * (nMax + 3)) / 2} coefficient rows for degree ${nMax}, got ${rows.length}`);
  }
  return { name, epoch, validFromYear: epoch, validUntilYear: epoch + validYears, nMax, g, h, dg, dh };
}

/** The JSON form that the `geomagnetism` package ships its older models in. */
export interface GeomagnetismJson {
  name: string;
  epoch: number;
  n_max: number;
  main_field_coeff_g: number[];
  main_field_coeff_h: number[];
  secular_var_coeff_g: number[];
  secular_var_coeff_h: number[];
}

export function fromGeomagnetismJson(json: GeomagnetismJson, name = json.name, validYears = 5): WmmCoefficients {
  return {
    name,
    epoch: json.epoch,
    validFromYear: json.epoch,
    validUntilYear: json.epoch + validYears,
    nMax: json.n_max,
    g: json.main_field_coeff_g.slice(),
    h: json.main_field_coeff_h.slice(),
    dg: json.secular_var_coeff_g.slice(),
    dh: json.secular_var_coeff_h.slice(),
  };
}
