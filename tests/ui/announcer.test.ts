/**
 * The main screen's live region (issue #21): what is drawn, at a calm rate, and the lines that call
 * for action said once when they change. Its contract: a reading at most every 3 s while it changes
 * and once more when it settles; at once when a heading appears or goes; a line once per kind.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { Announcer, NO_HEADING, READING_EVERY_MS } from '../../src/ui/announcer';

function region() {
  const writes: Array<{ atMs: number; text: string }> = [];
  let text = '';
  const el = {
    get textContent() {
      return text;
    },
    set textContent(v: string) {
      text = v;
      writes.push({ atMs: Date.now(), text: v });
    },
  };
  return { el: el as unknown as HTMLElement, writes, now: () => text };
}

describe('the live region', () => {
  beforeEach(() => {
    vi.useFakeTimers();
    vi.setSystemTime(0);
  });
  afterEach(() => {
    vi.useRealTimers();
  });
  const t = () => Date.now();

  it('a heading that appears is said at once, never "No heading" over it; a heading that goes likewise', () => {
    const r = region();
    const a = new Announcer(r.el);
    a.setReading(NO_HEADING, false, t());
    vi.advanceTimersByTime(300);
    a.setReading('210 degrees, SSW, true north', true, t());
    expect(r.now()).toBe('210 degrees, SSW, true north');
    vi.advanceTimersByTime(300);
    a.setReading(NO_HEADING, false, t());
    expect(r.now()).toBe(NO_HEADING);
  });

  it('a turning heading is said at most every 3 s, and the settled one is said in the end', () => {
    const r = region();
    const a = new Announcer(r.el);
    a.setReading('100 degrees, E, true north', true, t());
    for (let k = 1; k <= 80; k++) {
      vi.advanceTimersByTime(100);
      a.setReading(`${100 + k} degrees, ESE, true north`, true, t());
    }
    vi.advanceTimersByTime(READING_EVERY_MS);
    const gaps = r.writes.slice(1).map((w, i) => w.atMs - r.writes[i].atMs);
    expect(Math.min(...gaps)).toBeGreaterThanOrEqual(READING_EVERY_MS);
    expect(r.now()).toBe('180 degrees, ESE, true north');
  });

  it('a reading in a newly chosen unit or north is said at once, not after the calm interval', () => {
    const r = region();
    const a = new Announcer(r.el);
    a.setReading('90 degrees, E, true north', true, t(), 'deg true north');
    vi.advanceTimersByTime(200);
    a.setReading('1600 mils, E, true north', true, t(), 'mil-nato true north');
    expect(r.now()).toBe('1600 mils, E, true north');
    vi.advanceTimersByTime(200);
    a.setReading('1500 mils, E, magnetic north', true, t(), 'mil-nato magnetic north');
    expect(r.now()).toBe('1500 mils, E, magnetic north');
    // The same terms again: back to the calm rate.
    vi.advanceTimersByTime(200);
    a.setReading('1510 mils, E, magnetic north', true, t(), 'mil-nato magnetic north');
    expect(r.now()).toBe('1500 mils, E, magnetic north');
  });

  it('a line is said with the reading once when its kind changes, not on every reading', () => {
    const r = region();
    const a = new Announcer(r.el);
    a.setReading('70 degrees, ENE, true north', true, t());
    for (let k = 0; k < 20; k++) {
      vi.advanceTimersByTime(100);
      a.setLine('turn', 'right', `Bearing 100° T · back 280° T · turn ${30 - (k % 3)}° right`);
    }
    expect(r.writes.filter((w) => /turn \d+° right/.test(w.text))).toHaveLength(1);
    expect(r.now()).toBe('70 degrees, ENE, true north · Bearing 100° T · back 280° T · turn 30° right');
    a.setLine('turn', 'on course', 'Bearing 100° T · back 280° T · on course');
    expect(r.now()).toMatch(/on course$/);
  });
});
