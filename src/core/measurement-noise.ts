/**
 * How much one reading is believed as a measurement of the fused attitude (1σ), from its own
 * white noise and from the errors that persist over many readings (a step, a calibration
 * residual, the building's own field). A persistent error must count once per its correlation
 * time, whatever the sensor's rate: its variance is stretched by the readings it spans.
 */
import { RAD_PER_DEG } from './angles';

/**
 * How many readings, `dtS` apart, an error persisting for `correlationS` spans: a measurement's
 * variance is multiplied by this, so that a correlated error counts once per correlation time,
 * whatever the sensor's rate.
 */
export function correlatedReadings(correlationS: number, dtS: number): number {
  return dtS > 0 && dtS < correlationS ? correlationS / dtS : 1;
}

/** A white noise of `noiseUt` across a horizontal field of `horizontalUt` as a heading error, rad. */
export function whiteHeadingNoiseRad(noiseUt: number, horizontalUt: number): number {
  return Math.asin(Math.min(1, noiseUt / Math.max(horizontalUt, 1e-3)));
}

/** A white noise (rad) and a floor (degrees) that persists for `correlationS`, as one reading's σ, rad. */
export function headingSigmaRad(whiteRad: number, floorDeg: number, correlationS: number, dtS: number): number {
  const floorRad = floorDeg * RAD_PER_DEG;
  return Math.sqrt(whiteRad * whiteRad + floorRad * floorRad * correlatedReadings(correlationS, dtS));
}

/** How far one reading may stray, white noise and a floor in degrees together, rad (an innovation gate's width). */
export function gateWidthRad(whiteRad: number, gateFloorDeg: number): number {
  return Math.sqrt(whiteRad * whiteRad + (gateFloorDeg * RAD_PER_DEG) ** 2);
}

/** A σ per reading stretched for an error that persists for `correlationS`. */
export function persistentSigma(perReading: number, correlationS: number, dtS: number): number {
  return perReading * Math.sqrt(correlatedReadings(correlationS, dtS));
}

/** An innovation in units of its expected spread (the predicted variance and the gate's width together). */
export function innovationSigmas(innovationRad: number, predictedVarRad2: number, gateRad: number): number {
  return Math.abs(innovationRad) / Math.sqrt(predictedVarRad2 + gateRad * gateRad);
}
