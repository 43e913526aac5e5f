/**
 * The magnetic model for Node: NOAA's WMM2025.COF from wmm/ (the same file the worker bundles),
 * plus the older WMMs that the `geomagnetism` package ships, so that traces recorded before
 * 2025 use the model that was valid when they were recorded.
 */
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import { createMagneticModel, type MagneticModel, fromGeomagnetismJson, parseCof, type GeomagnetismJson, type WmmCoefficients } from '../core';

const require = createRequire(import.meta.url);

export const WMM2025_COF_PATH = fileURLToPath(new URL('../../wmm/WMM2025.COF', import.meta.url));

export function loadCoefficientSets(): WmmCoefficients[] {
  const wmm2025 = parseCof(readFileSync(WMM2025_COF_PATH, 'utf8'));
  // WMM2015v2 (NOAA's 2019 revision) supersedes the original WMM2015 for 2015.0–2020.0.
  const wmm2020 = fromGeomagnetismJson(require('geomagnetism/data/wmm-2020.json') as GeomagnetismJson);
  const wmm2015 = fromGeomagnetismJson(require('geomagnetism/data/wmm-2015v2.json') as GeomagnetismJson);
  return [wmm2025, wmm2020, wmm2015];
}

let cached: MagneticModel | null = null;
export function nodeMagneticModel(): MagneticModel {
  cached ??= createMagneticModel(loadCoefficientSets());
  return cached;
}
