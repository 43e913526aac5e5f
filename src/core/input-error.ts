/**
 * Bad input from outside the engine (a trace, a calibration file, a place, a model file, a
 * command line): one base class, so that every edge can tell "the input is wrong, say so and
 * stop" (exit 2, a message naming what) from a fault of ours. Per-reading math never throws;
 * these are thrown only where input enters.
 */
export class InputError extends Error {
  override name = 'InputError';
}

const UNSAFE = /[\u0000-\u001f\u007f-\u009f\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069\ufeff\ufffd]/g;

/**
 * Text from the input made safe for a one-line message: cut to `max` characters, control and
 * bidirectional characters escaped as \uXXXX, so that the message reads as written (a U+202E
 * in a file must not reverse the text after it, in a terminal or on the page).
 */
export function escapeForMessage(text: string, max = 120): string {
  const cut = text.length > max ? `${text.slice(0, max)}…` : text;
  return cut.replace(UNSAFE, (ch) => `\\u${ch.charCodeAt(0).toString(16).padStart(4, '0')}`);
}

/** A value from the input, quoted as JSON for a message, cut and escaped as escapeForMessage does. */
export function quoted(v: unknown, max = 80): string {
  return escapeForMessage(JSON.stringify(v) ?? String(v), max);
}
