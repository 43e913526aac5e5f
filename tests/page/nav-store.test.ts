/** What navigation keeps on the phone: read back as saved; damaged parts dropped with a message; storage full said. */
import { describe, expect, it } from 'vitest';
import { defaultNavPrefs, loadNavPrefs, RECENT_KEPT, saveNavPrefs, withRecent } from '../../src/page/nav-store';

function memory(initial: Record<string, string> = {}, full = false) {
  const m = new Map(Object.entries(initial));
  return { getItem: (k: string) => m.get(k) ?? null, setItem: (k: string, v: string) => { if (full) throw new Error('QuotaExceededError'); m.set(k, v); }, removeItem: (k: string) => { m.delete(k); }, m };
}

describe('navigation storage', () => {
  it('reads back what was saved', () => {
    const s = memory();
    const prefs = { ...defaultNavPrefs(), unit: 'mil-nato' as const, north: 'grid' as const, destination: { latDeg: 60.17, lonDeg: 24.95, name: 'Hut' }, correction: { offsetDeg: -3, uncertaintyDeg: 2.4, takenMs: 1.7e12 } };
    expect(saveNavPrefs(s, prefs)).toBeNull();
    expect(loadNavPrefs(s)).toEqual({ prefs, problem: null });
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
