/**
 * `compass`: the engine in Node (docs/command.md: every subcommand, option and exit code).
 * JSON to stdout only; messages to stderr; exit 0 ok, 2 bad input, 1 anything else.
 */
import {
  ALT_KM_RANGE,
  InputError,
  calibrationToJson,
  DeclinationInputError,
  type FieldAtPoint,
  CompassEngine,
  type EngineState,
  type AxisMode,
  parseIsoDateMs,
  replayTrace,
  type SensorRates,
} from '../core';
import { nodeMagneticModel } from '../node/node-model';
import { isFileSystemError, fileProblem, printable } from '../node/bad-input';
import { unitProblems } from '../core';
import { parseCliArgs, plainDecimal } from './args';
import { StdoutWriter } from './stdout-writer';
import { writeReplayLine } from './replay-line';

import { BadInput, loadCalibrationFile, loadJsonFile, loadTraceFile } from '../node/trace-file';
import { cmdReport, parseRates } from './report';
import { cmdPlot } from './plot';

export { BadInput };

const USAGE = `usage: compass <subcommand> [options]
  replay FILE [--axis auto|screen-up|camera] [--calibration CAL.json] [--no-calibration] [--no-gyro] [--source raw|orientation] [--vehicle] [--rates native|browser]
  calibrate FILE
  report [DIR] [--json]
  report --walks [DIR] [--json] [--rates native|browser|both]
  plot FILE [--out FILE.svg] [--calibration CAL.json]
  declination --lat DEG --lon DEG [--alt-km KM] [--date ISO-8601] [--extrapolate]
  declination --points FILE [--extrapolate]`;

function cmdReplay(args: string[], out: StdoutWriter): void {
  const { values, positionals } = parseCliArgs(args, {
    axis: 'string',
    calibration: 'string',
    'no-calibration': 'boolean',
    'no-gyro': 'boolean',
    vehicle: 'boolean',
    source: 'string',
    rates: 'string',
  });
  if (positionals.length !== 1) throw new BadInput('replay needs exactly one trace FILE');
  const rates = parseRates(values.rates, false) as SensorRates;
  const axis = (values.axis ?? 'auto') as AxisMode;
  if (axis !== 'auto' && axis !== 'screen-up' && axis !== 'camera') throw new BadInput(`--axis must be auto, screen-up or camera, got "${values.axis}"`);
  const source = values.source ?? 'raw';
  if (source !== 'raw' && source !== 'orientation') throw new BadInput(`--source must be raw or orientation, got "${values.source}"`);
  const orientation = source === 'orientation';
  const background = values['no-calibration'] !== true;
  const start = typeof values.calibration === 'string' ? loadCalibrationFile(values.calibration) : null;
  const trace = loadTraceFile(positionals[0]);
  if (orientation && !trace.orientation && !trace.compassHeading)
    throw new BadInput(`${positionals[0]}: --source orientation needs an orientation or a compassHeading stream, and this trace has neither`);
  for (const p of unitProblems(trace)) process.stderr.write(`compass: ${positionals[0]}: ${p}\n`);
  if (!trace.location && !trace.geolocation) process.stderr.write('compass: the trace has no location, so only magnetic headings are given\n');
  const engine = new CompassEngine(
    { axisMode: axis, backgroundCalibration: background, courseMode: values.vehicle === true ? 'vehicle' : 'offer' },
    nodeMagneticModel(),
  );
  if (start) engine.setCalibration(start);
  replayTrace(trace, engine, (state, _used, rowTMs) => writeReplayLine(out, state, orientation, rowTMs), {
    noGyro: values['no-gyro'] === true,
    source,
    rates,
  });
  if (engine.state.field?.outOfRange)
    process.stderr.write(`compass: the date is outside ${engine.state.field.model}'s validity; declination is extrapolated\n`);
  const c = engine.calibration;
  if (orientation)
    process.stderr.write(
      `compass: the platform's orientation${values['no-gyro'] === true || !trace.gyroscope ? ' alone' : ' with the gyroscope fused'}; no magnetometer calibration on this path\n`,
    );
  else
    process.stderr.write(
      `compass: calibration at the end: ${c.quality === 'none' ? 'none' : `${c.solver}-parameter, fit error ${c.fitErrorPercent.toFixed(2)}%, ${c.quality}`}${background ? '' : ' (background calibration off)'}\n`,
    );
  const sk = engine.state.diagnostics.skipped;
  const skippedTotal = sk.magnetometer + sk.accelerometer + sk.gyroscope + sk.screen + sk.position + sk.orientation;
  if (skippedTotal > 0) process.stderr.write(`compass: skipped readings ${JSON.stringify(sk)}\n`);
}

/**
 * `calibrate FILE`: the trace's readings go through the same engine and sample gate as in the
 * app, then the best solver the samples support is run once more on the whole buffer.
 */
function cmdCalibrate(args: string[], out: StdoutWriter): void {
  const { positionals } = parseCliArgs(args, {});
  if (positionals.length !== 1) throw new BadInput('calibrate needs exactly one trace FILE');
  const file = positionals[0];
  const trace = loadTraceFile(file);
  for (const p of unitProblems(trace)) process.stderr.write(`compass: ${file}: ${p}\n`);
  const engine = new CompassEngine({}, nodeMagneticModel());
  replayTrace(trace, engine, () => {});
  const expected = engine.state.field ? engine.state.field.totalIntensityUt : null;
  const result = engine.calibrator!.solve(expected);
  if ('reason' in result) throw new BadInput(`${file}: cannot calibrate: ${result.message}`);
  const { quality: _quality, ...json } = calibrationToJson(result);
  void _quality;
  process.stderr.write(
    `compass: ${result.solver}-parameter fit on ${result.samplesUsed} samples, ${Math.round(result.coverage * 100)}% coverage, fit error ${result.fitErrorPercent.toFixed(2)}% (${result.quality})\n`,
  );
  out.write(JSON.stringify(json) + '\n');
}

function fieldJson(f: FieldAtPoint): Record<string, unknown> {
  const o: Record<string, unknown> = {
    model: f.model,
    validFrom: f.validFrom,
    validUntil: f.validUntil,
    declination: Math.round(f.declinationDeg * 1e6) / 1e6,
    inclination: Math.round(f.inclinationDeg * 1e6) / 1e6,
    totalIntensityNt: Math.round(f.totalIntensityNt * 1e3) / 1e3,
    horizontalIntensityNt: Math.round(f.horizontalIntensityNt * 1e3) / 1e3,
  };
  if (f.outOfRange) o.outOfRange = true;
  return o;
}

/** A --points file is a list of a few places; a megabyte holds thousands. */
const MAX_POINTS_FILE_BYTES = 1 << 20;

const ISO_HELP = 'YYYY-MM-DD or YYYY-MM-DDTHH:MM[:SS][Z|±HH:MM], a real calendar day';

function parseDate(name: string, v: unknown): number {
  if (v === undefined || v === null) return Date.now();
  const ms = typeof v === 'string' ? parseIsoDateMs(v) : null;
  if (ms === null) throw new BadInput(`${name} must be an ISO 8601 date (${ISO_HELP}), got ${printable(JSON.stringify(v) ?? String(v))}`);
  return ms;
}

function lookup(where: string, lat: number, lon: number, altKm: number, dateMs: number, extrapolate: boolean): FieldAtPoint {
  let f: FieldAtPoint;
  try {
    f = nodeMagneticModel().fieldAt(lat, lon, altKm, dateMs);
  } catch (e) {
    if (e instanceof DeclinationInputError) throw new BadInput(`${where}${e.message}`);
    throw e;
  }
  // Years outside the model are a guess that grows worse each year (84.9° for the year 3000): only when asked.
  if (f.outOfRange && !extrapolate)
    throw new BadInput(
      `${where}${new Date(dateMs).toISOString().slice(0, 10)} is outside ${f.model}'s validity (${f.validFrom} to ${f.validUntil}); add --extrapolate for the model's answer anyway`,
    );
  return f;
}

/** A number of a --points entry: JSON has no hex or blanks, but 1e300 is a JSON number too. */
function pointNumber(where: string, name: string, v: unknown, min: number, max: number): number {
  if (typeof v !== 'number' || !(v >= min && v <= max))
    throw new BadInput(`${where}${name} must be a number in [${min}, ${max}], got ${printable(JSON.stringify(v) ?? String(v))}`);
  return v;
}

function cmdDeclination(args: string[], out: StdoutWriter): void {
  const { values, positionals } = parseCliArgs(args, {
    lat: 'string',
    lon: 'string',
    'alt-km': 'string',
    date: 'string',
    points: 'string',
    extrapolate: 'boolean',
  });
  if (positionals.length > 0) throw new BadInput(`declination takes no FILE argument (did you mean --points ${positionals[0]}?)`);
  const extrapolate = values.extrapolate === true;
  if (typeof values.points === 'string') {
    if (values.lat !== undefined || values.lon !== undefined || values['alt-km'] !== undefined || values.date !== undefined)
      throw new BadInput('--points takes the places from its FILE; --lat, --lon, --alt-km and --date go without it');
    const file = values.points;
    const list = loadJsonFile(file, MAX_POINTS_FILE_BYTES, 'a list of points');
    if (!Array.isArray(list)) throw new BadInput(`${file}: must be a JSON list of {"lat", "lon", "altKm", "date"}`);
    const results = list.map((p, i) => {
      const where = `${file}: point ${i}: `;
      if (typeof p !== 'object' || p === null || Array.isArray(p)) throw new BadInput(`${where}must be an object`);
      const q = p as Record<string, unknown>;
      const lat = pointNumber(where, 'lat', q.lat, -90, 90);
      const lon = pointNumber(where, 'lon', q.lon, -180, 180);
      const altKm = q.altKm === undefined ? 0 : pointNumber(where, 'altKm', q.altKm, ALT_KM_RANGE[0], ALT_KM_RANGE[1]);
      let dateMs: number;
      try {
        dateMs = parseDate('date', q.date);
      } catch (e) {
        throw new BadInput(where + (e as Error).message);
      }
      return fieldJson(lookup(where, lat, lon, altKm, dateMs, extrapolate));
    });
    for (const [i, r] of results.entries())
      if (r.outOfRange) process.stderr.write(`compass: point ${i} is outside the model's validity window; the answer is extrapolated\n`);
    out.write(JSON.stringify(results) + '\n');
    return;
  }
  if (values.lat === undefined || values.lon === undefined) throw new BadInput('declination needs --lat and --lon, or --points FILE');
  const lat = plainDecimal('--lat', 'a latitude', values.lat, -90, 90);
  const lon = plainDecimal('--lon', 'a longitude', values.lon, -180, 180);
  const altKm =
    values['alt-km'] === undefined ? 0 : plainDecimal('--alt-km', 'a height above the ellipsoid', values['alt-km'], ALT_KM_RANGE[0], ALT_KM_RANGE[1]);
  const dateMs = parseDate('--date', values.date);
  const f = lookup('', lat, lon, altKm, dateMs, extrapolate);
  if (f.outOfRange)
    process.stderr.write(
      `compass: ${new Date(dateMs).toISOString()} is outside ${f.model}'s validity (${f.validFrom} to ${f.validUntil}); the answer is extrapolated\n`,
    );
  out.write(JSON.stringify(fieldJson(f)) + '\n');
}

export function main(argv: string[]): number {
  const [sub, ...rest] = argv;
  const out = new StdoutWriter();
  try {
    switch (sub) {
      case 'replay':
        cmdReplay(rest, out);
        break;
      case 'declination':
        cmdDeclination(rest, out);
        break;
      case 'calibrate':
        cmdCalibrate(rest, out);
        break;
      case 'report':
        cmdReport(rest, out);
        break;
      case 'plot':
        cmdPlot(rest, out);
        break;
      case undefined:
      case '-h':
      case '--help':
        process.stderr.write(USAGE + '\n');
        return sub === undefined ? 2 : 0;
      default:
        throw new BadInput(`unknown subcommand "${sub}"\n${USAGE}`);
    }
    out.flush();
    return 0;
  } catch (e) {
    out.flush();
    if (e instanceof InputError) {
      process.stderr.write(`compass: ${e.message}\n`);
      return 2;
    }
    // A file that cannot be read or written is the user's to fix, said in one line, not a fault of ours.
    if (isFileSystemError(e)) {
      process.stderr.write(
        `compass: ${fileProblem(e.path ?? (e.syscall === 'write' ? 'stdout' : 'a file'), e, e.syscall === 'open' || e.syscall === 'read' ? 'cannot read' : `cannot ${e.syscall}`).message}\n`,
      );
      return 2;
    }
    process.stderr.write(`compass: internal error: ${(e as Error).stack ?? String(e)}\n`);
    return 1;
  }
}

process.exitCode = main(process.argv.slice(2));
