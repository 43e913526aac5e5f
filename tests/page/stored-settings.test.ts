/** What the page remembers: good records come back, damaged ones are dropped with a message, failing storage never throws. */
import { describe, expect, it } from 'vitest';
import { type StorageLike, loadManualDeclination, loadPosition, saveManualDeclination, savePosition } from '../../src/page/stored-settings';
import { parseDegrees } from '../../src/ui/settings';

class MemoryStorage implements StorageLike {
  readonly items = new Map<string, string>();
  full = false;
  getItem(k: string) {
    return this.items.get(k) ?? null;
  }
  setItem(k: string, v: string) {
    if (this.full) throw new DOMException('quota', 'QuotaExceededError');
    this.items.set(k, v);
  }
  removeItem(k: string) {
    this.items.delete(k);
  }
}

const HELSINKI = { latDeg: 60.17, lonDeg: 24.94, altKm: 0.02, fixMs: Date.UTC(2026, 11, 1), source: 'gps' as const };

describe('stored position and declination', () => {
  it('round-trips a position and a declination', () => {
    const s = new MemoryStorage();
    expect(savePosition(s, HELSINKI)).toBeNull();
    expect(loadPosition(s)).toEqual({ value: HELSINKI, problem: null });
    expect(saveManualDeclination(s, -7.5)).toBeNull();
    expect(loadManualDeclination(s)).toEqual({ value: -7.5, problem: null });
    expect(saveManualDeclination(s, null)).toBeNull();
    expect(loadManualDeclination(s)).toEqual({ value: null, problem: null });
  });

  it('drops damaged or impossible records with a message', () => {
    for (const text of [
      '{"latDeg": 91, "lonDeg": 0, "altKm": 0, "fixMs": 1, "source": "gps"}',
      '{"latDeg": "north"}',
      'not json',
      '[]',
      'null',
      JSON.stringify({ ...HELSINKI, lonDeg: NaN }),
      JSON.stringify({ ...HELSINKI, source: 'satellite' }),
    ]) {
      const s = new MemoryStorage();
      s.items.set('compass.position.v1', text);
      const r = loadPosition(s);
      expect(r.value).toBeNull();
      expect(r.problem).toMatch(/damaged and has been ignored/);
      expect(s.items.has('compass.position.v1')).toBe(false);
    }
  });

  it('drops a position dated in the future (a clock set back, a bad record) with a message: it would pass for a fresh fix', () => {
    const s = new MemoryStorage();
    const nowMs = Date.UTC(2026, 11, 17);
    s.items.set('compass.position.v1', JSON.stringify({ ...HELSINKI, fixMs: nowMs + 86_400_000 }));
    const r = loadPosition(s, nowMs);
    expect(r.value).toBeNull();
    expect(r.problem).toMatch(/dated in the future/);
    expect(s.items.has('compass.position.v1')).toBe(false);
    // A minute ahead is a clock's ordinary drift, not a bad record.
    s.items.set('compass.position.v1', JSON.stringify({ ...HELSINKI, fixMs: nowMs + 60_000 }));
    expect(loadPosition(s, nowMs).value).not.toBeNull();
  });

  it('full or missing storage: a message, no throw, nothing lost from memory', () => {
    const s = new MemoryStorage();
    s.full = true;
    expect(savePosition(s, HELSINKI)).toMatch(/could not be saved/);
    expect(savePosition(null, HELSINKI)).toMatch(/will not be remembered/);
    const throwing: StorageLike = {
      getItem() {
        throw new Error('blocked');
      },
      setItem() {
        throw new Error('blocked');
      },
      removeItem() {
        throw new Error('blocked');
      },
    };
    expect(loadPosition(throwing).problem).toMatch(/could not be read/);
    expect(saveManualDeclination(throwing, 3)).toMatch(/could not be saved/);
  });
});

describe('degrees typed by hand', () => {
  it('accepts signs, a decimal comma, the Unicode minus and a degree sign; refuses the rest and out-of-range values', () => {
    expect(parseDegrees('60.17', -90, 90)).toBe(60.17);
    expect(parseDegrees(' -33,9 ', -90, 90)).toBe(-33.9);
    expect(parseDegrees('−7.5°', -180, 180)).toBe(-7.5);
    expect(parseDegrees('+9', -180, 180)).toBe(9);
    for (const bad of ['', 'north', '1e3', '12.3.4', '91', '--5', '0x10']) expect(parseDegrees(bad, -90, 90)).toBeNull();
  });
});
