/**
 * Bad input from outside the engine (a trace, a calibration file, a place, a model file, a
 * command line): one base class, so that every edge can tell "the input is wrong, say so and
 * stop" (exit 2, a message naming what) from a fault of ours. Per-reading math never throws;
 * these are thrown only where input enters.
 */
export class InputError extends Error {
  override name = 'InputError';
}
