/**
 * Issue #20: a magnetometer that saturates, reads in the wrong unit, reads zeros, sends NaN or
 * runs its clock backwards must not leave the last heading standing with its ±: within a second
 * the engine says there is no heading, and why. A single bad reading among good ones is only
 * counted. The readings are those of a phone lying flat at a known heading (Berlin's field).
 */
import { describe, expect, it } from 'vitest';
import { CompassEngine } from '../../src/core';

const H_UT = 19,
  DOWN_UT = 46;
let seed = 1;
/** A real magnetometer's noise, ±0.1 µT (one that repeats a value bit for bit is a frozen one). */
function noiseUt(): number {
  seed = (seed * 16807) % 2147483647;
  return (seed / 2147483647 - 0.5) * 0.2;
}

/** Flat, screen up, top edge at magnetic heading h: the field in device axes, µT. */
function flatField(headingDeg: number): [number, number, number] {
  const h = (headingDeg * Math.PI) / 180;
  return [-H_UT * Math.sin(h) + noiseUt(), H_UT * Math.cos(h) + noiseUt(), -DOWN_UT + noiseUt()];
}

/** 2 s of good readings at 10 Hz (accelerometer at 60 Hz, gyroscope still), then `bad(t)` for 3 s; the state after each magnetometer reading. */
function run(bad: (i: number) => { t?: number; m: [number, number, number] }, opts: { gyro: boolean; accel?: [number, number, number] } = { gyro: true }) {
  const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up', gyroFusion: opts.gyro });
  const out: Array<{ t: number; heading: number | null; reason: string | null; phase: 'good' | 'bad' }> = [];
  let nextAccel = 0;
  const feedContext = (tMs: number) => {
    for (; nextAccel <= tMs; nextAccel += 1000 / 60) {
      e.accelerometer(nextAccel, ...(opts.accel ?? [0, 0, 9.81]));
      if (opts.gyro) e.gyroscope(nextAccel, 0, 0, 0);
    }
  };
  for (let i = 0; i < 20; i++) {
    const t = 100 + i * 100;
    feedContext(t);
    e.magnetometer(t, ...flatField(30));
    out.push({ t, heading: e.state.magneticHeadingDeg, reason: e.state.noHeadingReason, phase: 'good' });
  }
  for (let i = 0; i < 30; i++) {
    const r = bad(i);
    const t = 2100 + i * 100;
    feedContext(t);
    e.magnetometer(r.t ?? t, ...r.m);
    out.push({ t, heading: e.state.magneticHeadingDeg, reason: e.state.noHeadingReason, phase: 'bad' });
  }
  return { e, out };
}

/** The first time after the fault began at which no heading is stated with a reason, ms after onset (Infinity: never). */
function blankedAfterMs(out: ReturnType<typeof run>['out'], reason: string): number {
  const first = out.find((r) => r.phase === 'bad' && r.heading === null && r.reason === reason);
  return first ? first.t - 2100 : Infinity;
}

describe('refused readings never leave a heading standing', () => {
  it('the good readings give the heading the phone has (the scenario is right)', () => {
    const { out } = run(() => ({ m: flatField(30) }));
    const last = out.filter((r) => r.phase === 'good').at(-1)!;
    expect(last.heading).not.toBeNull();
    expect(Math.abs(((last.heading! - 30 + 540) % 360) - 180)).toBeLessThan(1);
  });

  for (const gyro of [true, false]) {
    describe(gyro ? 'with a gyroscope' : 'without a gyroscope', () => {
      it('a saturated magnetometer (5000 µT) gives no heading within a second, saying so', () => {
        const { out } = run(() => ({ m: [3000, 4000, 0] }), { gyro });
        expect(blankedAfterMs(out, 'saturated-magnetometer')).toBeLessThanOrEqual(1000);
        expect(out.at(-1)!.heading).toBeNull();
      });

      it('a magnetometer in nT (1000× the field) is named a likely unit error', () => {
        const { out } = run(() => ({ m: flatField(30).map((v) => v * 1000) as [number, number, number] }), { gyro });
        expect(blankedAfterMs(out, 'likely-unit-error')).toBeLessThanOrEqual(1000);
      });

      it('a magnetometer in gauss (a hundredth of the field) is named a likely unit error', () => {
        const { out } = run(() => ({ m: flatField(30).map((v) => v / 100) as [number, number, number] }), { gyro });
        expect(blankedAfterMs(out, 'likely-unit-error')).toBeLessThanOrEqual(1000);
      });

      it('exact zeros and NaN give no heading within a second, each with its reason', () => {
        expect(blankedAfterMs(run(() => ({ m: [0, 0, 0] }), { gyro }).out, 'zero-magnetometer')).toBeLessThanOrEqual(1000);
        expect(blankedAfterMs(run(() => ({ m: [NaN, 1, 2] }), { gyro }).out, 'magnetometer-not-a-number')).toBeLessThanOrEqual(1000);
        expect(blankedAfterMs(run(() => ({ m: [Infinity, 1, 2] }), { gyro }).out, 'magnetometer-not-a-number')).toBeLessThanOrEqual(1000);
      });

      it('timestamps running backwards give no heading within a second (not 10–15 s of the old one)', () => {
        // Each reading 100 ms before the one before it: the sensor's clock runs backwards.
        const { out } = run((i) => ({ t: 2000 - (i + 1) * 100, m: flatField(120) }), { gyro });
        expect(blankedAfterMs(out, 'time-backwards')).toBeLessThanOrEqual(1000);
      });

      it('one bad reading among good ones is a glitch: counted, the heading stays', () => {
        const { e, out } = run((i) => ({ m: i === 3 ? [NaN, 0, 0] : flatField(30) }), { gyro });
        expect(out.filter((r) => r.phase === 'bad').every((r) => r.heading !== null)).toBe(true);
        expect(e.state.diagnostics.skipped.magnetometer).toBe(1);
      });

      it('the heading comes back once the readings are good again', () => {
        const { out } = run((i) => ({ m: i < 15 ? [3000, 4000, 0] : flatField(30) }), { gyro });
        const back = out.filter((r) => r.phase === 'bad' && r.t >= 2100 + 15 * 100);
        expect(back.some((r) => r.heading !== null && Math.abs(((r.heading - 30 + 540) % 360) - 180) < 2)).toBe(true);
      });
    });
  }

  it('an accelerometer in g (|a| ≈ 1) gives no heading, named as a unit error, not a tilted one', () => {
    const { out } = run(() => ({ m: flatField(30) }), { gyro: false, accel: [0, 0.1, 1] });
    const named = out.filter((r) => r.heading === null && r.reason === 'accelerometer-unit-error');
    expect(named.length).toBeGreaterThan(0);
    // Once said, never a heading drawn from it.
    expect(out.slice(out.indexOf(named[0])).every((r) => r.heading === null)).toBe(true);
  });
});

describe('a refused reading followed by silence', () => {
  it("a magnetometer that sends one saturated reading and then nothing new (the Generic Sensor API reports only changes) loses its heading by the accelerometer's clock", () => {
    const e = new CompassEngine({ backgroundCalibration: false, axisMode: 'screen-up', gyroFusion: false });
    let tAccel = 0;
    for (let i = 0; i < 20; i++) {
      const t = 100 + i * 100;
      for (; tAccel <= t; tAccel += 1000 / 60) e.accelerometer(tAccel, 0, 0, 9.81);
      e.magnetometer(t, ...flatField(30));
    }
    expect(e.state.magneticHeadingDeg).not.toBeNull();
    e.magnetometer(2100, 3000, 4000, 0);
    // Only the accelerometer from now on, for 0.6 s.
    for (; tAccel <= 2700; tAccel += 1000 / 60) e.accelerometer(tAccel, 0, 0, 9.81);
    expect(e.state.magneticHeadingDeg).toBeNull();
    expect(e.state.noHeadingReason).toBe('saturated-magnetometer');
  });
});
