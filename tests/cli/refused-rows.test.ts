/**
 * Issue #20: `compass replay` writes every magnetometer row at its own time, refused rows too
 * (not the last used row's time and heading again), and once the refused rows run on for a
 * second there is no heading on them.
 */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';

/** The reproducer, longer: a flat phone's field for 1 s, then a saturated magnetometer (3000 µT) for 1.5 s, then zeros. */
function saturatedTrace(): string {
  const mag: number[][] = [];
  for (let t = 100; t <= 1000; t += 100) mag.push([t, -2.4 + (t % 300) / 1000, 9.2, -51.5]);
  for (let t = 1100; t <= 2600; t += 100) mag.push([t, 3000, 0, 0]);
  mag.push([2700, 0, 0, 0]);
  const acc: number[][] = [];
  for (let t = 0; t <= 2700; t += 20) acc.push([t, 0.4, 1.1, 9.76]);
  return JSON.stringify({
    format: 'compass-trace',
    version: 1,
    meta: { recordedAt: '2026-06-01T12:00:00Z' },
    location: { lat: 60.17, lon: 24.94, altKm: 0 },
    magnetometer: mag,
    accelerometer: acc,
  });
}

describe('replay of refused rows', () => {
  it('each row is written at its own time; a second of refused rows gives no heading and no ±', () => {
    const file = join(mkdtempSync(join(tmpdir(), 'sat-')), 'sat.trace.json');
    writeFileSync(file, saturatedTrace());
    const stdout = execFileSync(process.execPath, [join(__dirname, '../../bin/compass.mjs'), 'replay', file], {
      encoding: 'utf8',
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    const lines = stdout
      .trim()
      .split('\n')
      .map((l) => JSON.parse(l) as { t: number; heading: number | null; magneticHeading: number | null; accuracyDeg: number | null });
    expect(lines.map((l) => l.t)).toEqual([
      ...Array.from({ length: 10 }, (_, i) => 100 + i * 100),
      ...Array.from({ length: 16 }, (_, i) => 1100 + i * 100),
      2700,
    ]);
    expect(lines[9].heading).not.toBeNull();
    // A second after the first saturated row, and from then on, no heading and no ±.
    for (const l of lines.filter((x) => x.t >= 2100)) {
      expect(l.heading).toBeNull();
      expect(l.magneticHeading).toBeNull();
      expect(l.accuracyDeg).toBeNull();
    }
  });
});
