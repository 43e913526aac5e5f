import type { NoHeadingReason } from '../core';

/** "1 sample", "2 samples", "0 samples": a count with its noun agreeing. */
export const count = (n: number, singular: string, plural = `${singular}s`): string => `${n} ${n === 1 ? singular : plural}`;

/**
 * Why there is no heading, as the page says it under the rose: what is wrong and, where the
 * user can do something, what. null: said elsewhere (the sensor line says a magnetometer is
 * missing or silent; a disturbed field is said with its cause, from interferenceWhy).
 */
export const NO_HEADING_WORDS: Record<NoHeadingReason, string | null> = {
  'no-magnetometer': null,
  'no-accelerometer': 'No heading yet: no usable reading from the accelerometer, and without it the compass cannot tell which way is down.',
  'stale-accelerometer': 'No heading: the accelerometer stopped sending readings, and without it the compass cannot tell which way is down.',
  'vertical-axis': 'Tilt the phone a little: straight up or down has no heading.',
  'field-parallel-to-gravity': 'No heading: the magnetic field here points straight down (or a magnet is right under the phone), so it shows no direction.',
  'os-uncalibrated': 'The phone’s compass needs calibrating: wave it in a figure eight.',
  'frozen-magnetometer': 'No heading: the magnetometer repeats one reading exactly, so it has stopped measuring. Restart the browser, or the phone.',
  'disturbed-field': null,
  'saturated-magnetometer':
    'No heading: the magnetometer reads a field far stronger than the Earth’s and is saturated, as next to a magnet or a speaker. Move the phone away from it.',
  'magnetometer-not-a-number': 'No heading: the magnetometer sends readings that are not numbers. Restart the browser, or the phone.',
  'time-backwards': 'No heading: the sensors’ clock runs backwards, so their readings cannot be put in order. Reload the page; if it stays, restart the phone.',
  'likely-unit-error':
    'No heading: the magnetometer reads about a thousand times too much or a hundred times too little, as if in nT or gauss instead of µT. The browser or the sensor’s driver reports the wrong unit.',
  'zero-magnetometer': 'No heading: the magnetometer reads exactly zero, so it is not measuring. Restart the browser, or the phone.',
  'accelerometer-unit-error':
    'No heading: the accelerometer reads about a tenth of gravity, as if in g instead of m/s², so it cannot tell which way is down. The browser or the sensor’s driver reports the wrong unit.',
};

/** The sentence for a reason, or null; a reason with no words (one from a newer engine) is still said, plainly. */
export function noHeadingWords(reason: string | null): string | null {
  if (reason === null) return null;
  if (Object.hasOwn(NO_HEADING_WORDS, reason)) return NO_HEADING_WORDS[reason as keyof typeof NO_HEADING_WORDS];
  return `No heading (${reason}).`;
}
