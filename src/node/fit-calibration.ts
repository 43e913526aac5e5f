/** The calibration `compass calibrate` finds on a trace: its readings through the engine's own sample gate, then the best solver once more on the whole buffer. */
import { toCalibration, type MagCalibration, CompassEngine, replayTrace, type Trace } from '../core';
import { nodeMagneticModel } from './node-model';

/** The fit (null when the samples cannot support one), and a line saying what it is or why not. */
export function fitCalibration(trace: Trace): { calibration: MagCalibration | null; message: string } {
  const e = new CompassEngine({}, nodeMagneticModel());
  replayTrace(trace, e, () => {});
  const r = e.calibrator!.solve(e.state.field ? e.state.field.totalIntensityUt : null);
  if ('reason' in r) return { calibration: null, message: r.message };
  return { calibration: toCalibration(r), message: `${r.solver}-parameter, fit error ${r.fitErrorPercent.toFixed(2)}%` };
}
