/**
 * ISO 8601 dates as the command and the trace format take them, and nothing else:
 * `YYYY-MM-DD`, or `YYYY-MM-DDTHH:MM[:SS[.fff…]]` with `Z`, `±HH:MM` or `±HHMM` (no zone means UTC, so that an
 * answer never depends on the machine's time zone). `Date.parse` alone is too kind: it turns
 * "June 5" into 2001-06-05 and rolls 2026-02-30 over into March; a date is either a real
 * calendar day and time or refused.
 */

const ISO = /^(\d{4})-(\d{2})-(\d{2})(?:T(\d{2}):(\d{2})(?::(\d{2})(\.\d{1,9})?)?(Z|[+-]\d{2}:?\d{2})?)?$/;

const DAYS = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
const leap = (y: number) => (y % 4 === 0 && y % 100 !== 0) || y % 400 === 0;
const daysIn = (year: number, month: number) => (month === 2 && leap(year) ? 29 : DAYS[month - 1]);

/** Epoch ms of an ISO 8601 date, or null when `text` is not one (or names no real day or time). */
export function parseIsoDateMs(text: string): number | null {
  const m = ISO.exec(text);
  if (!m) return null;
  const [, ys, mos, ds, hs, mis, ss, frac, zone] = m;
  const year = +ys,
    month = +mos,
    day = +ds;
  const hour = hs === undefined ? 0 : +hs,
    minute = mis === undefined ? 0 : +mis,
    second = ss === undefined ? 0 : +ss;
  if (month < 1 || month > 12 || day < 1 || day > daysIn(year, month)) return null;
  if (hour > 23 || minute > 59 || second > 59) return null;
  let offsetMin = 0;
  if (zone !== undefined && zone !== 'Z') {
    const oh = +zone.slice(1, 3),
      om = +zone.slice(-2);
    if (oh > 23 || om > 59) return null;
    offsetMin = (zone[0] === '-' ? -1 : 1) * (oh * 60 + om);
  }
  // Date.UTC reads years 0–99 as 1900–1999; setUTCFullYear does not.
  const d = new Date(Date.UTC(2000, month - 1, day, hour, minute, second));
  d.setUTCFullYear(year);
  const ms = d.getTime() + (frac === undefined ? 0 : Math.round(Number(frac) * 1000)) - offsetMin * 60_000;
  return Number.isFinite(ms) ? ms : null;
}
