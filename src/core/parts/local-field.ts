/**
 * The field as the interference judge sees it: each reading's strength and dip with the slack
 * its tilt leaves, the local field the judge has learned (reported in the state), and how far a
 * reading may be bent from that local field, as a heading error.
 */
import { asinDeg } from '../accuracy';
import { RAD_PER_DEG } from '../angles';
import type { FieldReading } from '../interference';
import type { EngineParts } from './parts';

export interface LocalFieldSettings {
  /** The tilt error below which the dip may teach the local field, rad (2°). */
  trustedTiltRad: number;
  /** The dip's slack is this many σ of the tilt the dip is measured against (a 3σ gate, as the others). */
  dipSlackSigmas: number;
  /** While gravity settles, dip slack per degree of its lag: a tilt error moves the measured dip by up to itself; twice that leaves a margin (chosen on the hold scenarios, issue #13). */
  dipSlackPerLag: number;
  /** A settling gravity is credited at least this much lag, degrees (chosen on the hold scenarios, issue #13). */
  minSettlingLagDeg: number;
}

export const defaultLocalFieldSettings: Readonly<LocalFieldSettings> = {
  trustedTiltRad: 2 * RAD_PER_DEG,
  dipSlackSigmas: 3,
  dipSlackPerLag: 2,
  minSettlingLagDeg: 5,
};

/** This reading's field for the judge (the state's strength and dip), with the dip's slack and whether the dip may teach. */
export function fieldReading(p: EngineParts, tMs: number, dipSlackDeg: number, dipTrusted: boolean): FieldReading {
  const st = p.state,
    r = p.fieldReading;
  r.tMs = tMs;
  r.fieldUt = st.fieldUt;
  r.dipDeg = st.dipDeg;
  r.dipSlackDeg = dipSlackDeg;
  r.dipTrusted = dipTrusted;
  r.modelFieldUt = st.field ? st.field.totalIntensityUt : NaN;
  r.modelDipDeg = st.field ? st.field.inclinationDeg : NaN;
  return r;
}

/** The local field the judge has learned, into the state (NaN until known). */
export function noteLocalField(p: EngineParts): void {
  const it = p.interference;
  p.state.localFieldUt = it.localFieldUt;
  p.state.localDipDeg = it.localDipKnown ? it.localDipDeg : NaN;
}

/**
 * How far the field now may be bent from the local one, as a heading error, degrees. The least
 * disturbance that explains the reading is the distance from it to the local field's cone (its
 * strength and dip, any heading): d² = (|m_h| − |e_h|)² + (m_v − e_v)². A disturbance that large
 * across the horizontal field turns the heading by asin(d / H); nothing says it was not across.
 */
export function bendDeg(p: EngineParts): number {
  const st = p.state,
    it = p.interference;
  if (!Number.isFinite(it.localFieldUt)) return 0;
  const dip = st.dipDeg * RAD_PER_DEG;
  const localDip = (it.localDipKnown ? it.localDipDeg : st.dipDeg) * RAD_PER_DEG;
  const mh = st.fieldUt * Math.cos(dip),
    mv = st.fieldUt * Math.sin(dip);
  const eh = it.localFieldUt * Math.cos(localDip),
    ev = it.localFieldUt * Math.sin(localDip);
  return asinDeg(Math.sqrt((mh - eh) ** 2 + (mv - ev) ** 2), Math.max(eh, 1e-3));
}
