/** ISO 8601 dates only, and real calendar days (issue #20, item 11). The truth is Date.UTC of the same fields. */
import { describe, expect, it } from 'vitest';
import { parseIsoDateMs } from '../../src/core/iso-date';

describe('ISO 8601 dates', () => {
  it.each([
    ['2026-06-05', Date.UTC(2026, 5, 5)],
    ['2024-02-29', Date.UTC(2024, 1, 29)],
    ['2000-02-29', Date.UTC(2000, 1, 29)],
    ['2026-06-05T12:30', Date.UTC(2026, 5, 5, 12, 30)],
    ['2026-06-05T12:30:15Z', Date.UTC(2026, 5, 5, 12, 30, 15)],
    ['2026-06-05T12:30:15.25Z', Date.UTC(2026, 5, 5, 12, 30, 15, 250)],
    ['2026-06-05T12:30:00+02:00', Date.UTC(2026, 5, 5, 10, 30)],
    ['2026-06-05T01:00:00-05:30', Date.UTC(2026, 5, 5, 6, 30)],
    ['2026-06-05T01:00:00-0530', Date.UTC(2026, 5, 5, 6, 30)],
    ['2026-12-31T23:59:59Z', Date.UTC(2026, 11, 31, 23, 59, 59)],
  ])('%s is read as the day and time it names (no zone: UTC)', (text, ms) => {
    expect(parseIsoDateMs(text)).toBe(ms);
  });

  it('a year below 100 is that year, not 19xx', () => {
    expect(new Date(parseIsoDateMs('0050-03-01')!).getUTCFullYear()).toBe(50);
  });

  it.each([
    'June 5',
    'June 5, 2026',
    '2026-02-30',
    '2023-02-29',
    '1900-02-29',
    '2026-04-31',
    '2026-13-01',
    '2026-00-10',
    '2026-06-00',
    '2026-06-05T24:00',
    '2026-06-05T12:60',
    '2026-06-05T12:00:60Z',
    '2026-06-05T12:00+25:00',
    '2026-06-05T12:00+05:3',
    '2026-06-05T12:00+0:30',
    '2026-6-5',
    '26-06-05',
    '2026/06/05',
    ' 2026-06-05',
    '2026-06-05 12:00',
    '20260605',
    '-271821-04-20T00:00:00Z',
    '+275760-09-13',
    '',
    'yesterday',
  ])('%j is refused', (text) => {
    expect(parseIsoDateMs(text)).toBeNull();
  });
});
