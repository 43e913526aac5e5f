import { describe, expect, it } from 'vitest';
import { createAxisSelect, updateAxisSelect } from '../../src/core/axis-select';

describe('automatic axis', () => {
  it('flat is screen-up, upright is camera, face down is screen-up', () => {
    expect(updateAxisSelect(createAxisSelect(), 5)).toBe('screen-up');
    expect(updateAxisSelect(createAxisSelect(), 85)).toBe('camera');
    expect(updateAxisSelect(createAxisSelect(), 175)).toBe('screen-up');
  });

  it('does not flip back and forth at the 45° boundary', () => {
    const s = createAxisSelect();
    updateAxisSelect(s, 30);
    const seen = new Set<string>();
    for (let k = 0; k < 200; k++) seen.add(updateAxisSelect(s, 45 + 8 * Math.sin(k)));
    expect([...seen]).toEqual(['screen-up']);
    updateAxisSelect(s, 60);
    seen.clear();
    for (let k = 0; k < 200; k++) seen.add(updateAxisSelect(s, 45 + 8 * Math.sin(k)));
    expect([...seen]).toEqual(['camera']);
  });

  it('stays on camera when tipped past vertical (screen tilting towards the ground)', () => {
    const s = createAxisSelect();
    for (const tilt of [70, 85, 90, 95, 110, 125]) expect(updateAxisSelect(s, tilt)).toBe('camera');
  });

  it('a fixed mode never changes', () => {
    const s = createAxisSelect('screen-up');
    expect(updateAxisSelect(s, 90)).toBe('screen-up');
    expect(updateAxisSelect(createAxisSelect('camera'), 0)).toBe('camera');
  });
});
