/**
 * What the stated accuracy is made from (accuracy.ts), filled from the parts for this reading:
 * the calibration's residual, the field against the local one and the model's, how far the
 * reference direction is from the vertical, and the judge's verdict. Each path then adds its own.
 */
import type { AccuracyInputs } from '../accuracy';
import { calibrationResidualUt } from './calibration-feed';
import type { EngineParts } from './parts';

export function accuracyInputs(p: EngineParts, tMs: number, horizontalShare: number): AccuracyInputs {
  const st = p.state,
    a = p.accuracyIn;
  a.tMs = tMs;
  a.residualUt = calibrationResidualUt(p.feed);
  a.fieldUt = st.fieldUt;
  a.horizontalFieldUt = p.tilt.horizontalFieldUt;
  a.dipDeg = st.dipDeg;
  a.localFieldUt = st.localFieldUt;
  a.localDipDeg = st.localDipDeg;
  a.modelFieldUt = st.field ? st.field.totalIntensityUt : NaN;
  a.modelDipDeg = st.field ? st.field.inclinationDeg : NaN;
  a.horizontalShare = horizontalShare;
  a.disturbed = st.disturbed;
  a.headingSdDeg = 0;
  a.innovationDeg = NaN;
  a.shakeTiltRad = 0;
  a.directionScatterRad = 0;
  a.filterNoiseDeg = 0;
  a.heldS = 0;
  a.bendDeg = 0;
  a.platformScatterDeg = NaN;
  a.platformConflictDeg = NaN;
  const it = p.interference;
  a.localFieldSdUt = Math.sqrt(it.localFieldVarUt2);
  a.localDipSdDeg = Math.sqrt(it.localDipVarDeg2);
  return a;
}
