/** What navigation keeps on the phone: read back as saved; damaged parts dropped with a message; storage full said. */
import { describe, expect, it } from 'vitest';
import { defaultNavPrefs, loadNavPrefs, RECENT_KEPT, saveNavPrefs, withRecent } from '../../src/page/nav-store';

function memory(initial: Record<string, string> = {}, full = false) {
  const m = new Map(Object.entries(initial));
  return {
    getItem: (k: string) => m.get(k) ?? null,
    setItem: (k: string, v: string) => {
      if (full) throw new Error('QuotaExceededError');
      m.set(k, v);
    },
    removeItem: (k: string) => {
      m.delete(k);
    },
    m,
  };
}

describe('navigation storage', () => {
  it('reads back what was saved', () => {
    const s = memory();
    const prefs = {
      ...defaultNavPrefs(),
      unit: 'mil-nato' as const,
      north: 'grid' as const,
      destination: { latDeg: 60.17, lonDeg: 24.95, name: 'Hut' },
      correction: { offsetDeg: -3, uncertaintyDeg: 2.4, takenMs: 1.7e12 },
    };
    expect(saveNavPrefs(s, prefs)).toBeNull();
    expect(loadNavPrefs(s, 1.7e12 + 86_400_000)).toEqual({ prefs, problem: null });
  });

  it('drops a damaged part with a message and keeps the rest; unreadable JSON is the defaults', () => {
    const s = memory({ 'compass.navigation.v1': JSON.stringify({ unit: 'furlongs', north: 'grid', destination: { latDeg: 95, lonDeg: 0, name: null } }) });
    const r = loadNavPrefs(s);
    expect(r.prefs.unit).toBe('deg');
    expect(r.prefs.north).toBe('grid');
    expect(r.prefs.destination).toBeNull();
    expect(r.problem).toMatch(/damaged/);
    expect(loadNavPrefs(memory({ 'compass.navigation.v1': '{nope' })).prefs).toEqual(defaultNavPrefs());
  });

  it('says when storage is full, and when there is none', () => {
    expect(saveNavPrefs(memory({}, true), defaultNavPrefs())).toMatch(/could not be saved/);
    expect(saveNavPrefs(null, defaultNavPrefs())).toMatch(/no storage/);
  });

  it('keeps the last five destinations, newest first, the same place once', () => {
    let recent = [] as ReturnType<typeof defaultNavPrefs>['recent'];
    for (let i = 0; i < 7; i++) recent = withRecent(recent, { latDeg: i, lonDeg: i, name: `p${i}` });
    recent = withRecent(recent, { latDeg: 4, lonDeg: 4, name: 'again' });
    expect(recent.length).toBe(RECENT_KEPT);
    expect(recent.map((r) => r.name)).toEqual(['again', 'p6', 'p5', 'p3', 'p2']);
  });
});

describe('a kept sun correction is checked against what a sighting can give (issue #20.4)', () => {
  const NOW = Date.UTC(2026, 11, 17, 10);
  const DAY = 86_400_000;
  const stored = (correction: unknown) => memory({ 'compass.navigation.v1': JSON.stringify({ unit: 'deg', correction }) });

  it('+170° with uncertainty 0 taken in 1970 is refused with a word, not applied; the other settings stay', () => {
    const r = loadNavPrefs(
      memory({ 'compass.navigation.v1': JSON.stringify({ unit: 'grad', correction: { offsetDeg: 170, uncertaintyDeg: 0, takenMs: 0 } }) }),
      NOW,
    );
    expect(r.prefs.correction).toBeNull();
    expect(r.prefs.unit).toBe('grad');
    expect(r.problem).toMatch(/sun correction .* \+170\.0°, more than a sighting corrects .*not applied/);
  });

  it('each bound on its own: the size, the uncertainty, the age, the future', () => {
    const ok = { offsetDeg: -3, uncertaintyDeg: 1.5, takenMs: NOW - 30 * DAY };
    expect(loadNavPrefs(stored(ok), NOW)).toEqual({ prefs: { ...defaultNavPrefs(), correction: ok }, problem: null });
    const bad: Array<[object, RegExp]> = [
      [{ ...ok, offsetDeg: 20.5 }, /\+20\.5°, more than a sighting corrects/],
      [{ ...ok, offsetDeg: -25 }, /−25\.0°/],
      [{ ...ok, uncertaintyDeg: 0 }, /uncertainty of 0°/],
      [{ ...ok, uncertaintyDeg: -1 }, /uncertainty of -1°/],
      [{ ...ok, takenMs: NOW - 400 * DAY }, /more than a year ago/],
      [{ ...ok, takenMs: NOW + 2 * DAY }, /in the future/],
      [{ ...ok, offsetDeg: null }, /damaged/],
    ];
    for (const [c, says] of bad) {
      const r = loadNavPrefs(stored(c), NOW);
      expect(r.prefs.correction, JSON.stringify(c)).toBeNull();
      expect(r.problem, JSON.stringify(c)).toMatch(says);
    }
  });

  it('a stored name with bidi controls is kept without them', () => {
    const s = memory({
      'compass.navigation.v1': JSON.stringify({
        destination: { latDeg: 1, lonDeg: 2, name: '\u202EHut\u202C' },
        recent: [{ latDeg: 1, lonDeg: 2, name: 'A\u2067B' }],
      }),
    });
    const r = loadNavPrefs(s, NOW);
    expect(r.prefs.destination?.name).toBe('Hut');
    expect(r.prefs.recent[0].name).toBe('AB');
  });
});
