/**
 * Calibration against known answers: a phone tumbled through every orientation with a known
 * hard-iron offset and soft-iron matrix; the solvers must find them. Degenerate data must be
 * refused, with the reason.
 */
import { describe, expect, it } from 'vitest';
import { Calibrator, toCalibration } from '../../src/core/calibration/calibrator';
import { fit4, fit7, fit10 } from '../../src/core/calibration/fit';
import { det3 } from '../../src/core/calibration/linalg';
import { CompassEngine } from '../../src/core/engine';
import { nodeMagneticModel } from '../../src/node/node-model';
import { type Distortion, latticeOrientation, randomDistortion, tumble } from '../../src/sim/tumble';
import { type M3, attitude, headingError, readings, referenceDevice, rng, trueHeadingOf, worldField } from '../../src/sim/scenario';

function calibrate(rows: ReturnType<typeof tumble>) {
  const c = new Calibrator();
  for (const r of rows) c.add(r.tMs, r.raw[0], r.raw[1], r.raw[2], r.acc[0], r.acc[1], r.acc[2]);
  return c;
}

/** max |M − I| for M = W⁻¹_fit · W_true scaled to determinant 1: the soft iron "up to scale". */
function softIronError(fitInv: ArrayLike<number>, w: M3): number {
  const m = new Float64Array(9);
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) m[i * 3 + j] += fitInv[i * 3 + k] * w[k * 3 + j];
  const s = Math.cbrt(det3(m));
  let worst = 0;
  for (let i = 0; i < 9; i++) worst = Math.max(worst, Math.abs(m[i] / s - (i % 4 === 0 ? 1 : 0)));
  return worst;
}

describe('calibration solvers on 40 s of tumbling (0.4 µT noise)', () => {
  const cases: Array<{ name: string; offset: number; field: number; seed: number }> = [];
  let seed = 1;
  for (const offset of [15, 40, 90, 420])
    for (const field of [25, 48, 65]) cases.push({ name: `offset ${offset} µT, field ${field} µT`, offset, field, seed: seed++ });

  for (const c of cases) {
    it(`10-parameter: ${c.name}, soft iron ±12% / ±6%`, () => {
      const d = randomDistortion(c.seed, c.offset);
      const cal = calibrate(tumble({ seed: c.seed, seconds: 40, hz: 10, fieldUt: c.field, distortion: d }));
      const r = cal.solve(null);
      if ('reason' in r) throw new Error(r.message);
      expect(r.solver).toBe(10);
      const offErr = Math.hypot(r.offsetUt[0] - d.offsetUt[0], r.offsetUt[1] - d.offsetUt[1], r.offsetUt[2] - d.offsetUt[2]);
      expect(offErr).toBeLessThan(0.5);
      expect(softIronError(r.softIron, d.softIron)).toBeLessThan(0.015);
      // The soft iron's overall scale cannot be told from the field's: the fit gives the
      // strength seen through W scaled to determinant 1, i.e. B·det(W)^⅓.
      const expected = c.field * Math.cbrt(det3(d.softIron));
      expect(Math.abs(r.fieldStrengthUt - expected) / expected).toBeLessThan(0.01);
      expect(r.quality).toBe('good');
    });
  }

  it('the 4- and 7-parameter solvers on the distortions they model', () => {
    const hardOnly: Distortion = { offsetUt: [30, -60, 12], softIron: [1, 0, 0, 0, 1, 0, 0, 0, 1] };
    const rows4 = tumble({ seed: 50, seconds: 40, hz: 10, fieldUt: 50, distortion: hardOnly });
    const s4 = new Float64Array(rows4.flatMap((r) => r.raw));
    const f4 = fit4(s4, rows4.length)!;
    expect(Math.hypot(f4.offsetUt[0] - 30, f4.offsetUt[1] + 60, f4.offsetUt[2] - 12)).toBeLessThan(0.5);
    expect(f4.fieldStrengthUt).toBeCloseTo(50, 0);
    const diag: Distortion = { offsetUt: [-20, 5, 70], softIron: [1.1, 0, 0, 0, 0.92, 0, 0, 0, 1.03] };
    const rows7 = tumble({ seed: 51, seconds: 40, hz: 10, fieldUt: 45, distortion: diag });
    const f7 = fit7(new Float64Array(rows7.flatMap((r) => r.raw)), rows7.length)!;
    expect(Math.hypot(f7.offsetUt[0] + 20, f7.offsetUt[1] - 5, f7.offsetUt[2] - 70)).toBeLessThan(0.5);
    expect(softIronError(f7.softIron, diag.softIron)).toBeLessThan(0.015);
    // And the 10-parameter solver agrees on the same data.
    const f10 = fit10(new Float64Array(rows7.flatMap((r) => r.raw)), rows7.length)!;
    expect(softIronError(f10.softIron, diag.softIron)).toBeLessThan(0.015);
  });
});

describe('refusals: data that cannot support a fit', () => {
  const d = randomDistortion(7, 50);
  it('a phone only turned while lying flat', () => {
    const c = new Calibrator();
    const field = worldField(0, 60, 50);
    for (let k = 0; k < 600; k++) {
      const { mag, acc } = readings(attitude(k * 3, 2 * Math.sin(k / 10), 2 * Math.cos(k / 13)), field);
      c.add(k * 50, mag[0] + 40, mag[1] - 20, mag[2] + 5, acc[0], acc[1], acc[2]);
    }
    const r = c.solve(null);
    expect('reason' in r && r.reason).toMatch(/too-few-samples|not-diverse/);
  });

  it('a handful of samples', () => {
    const c = calibrate(tumble({ seed: 8, seconds: 1.5, hz: 10, fieldUt: 50, distortion: d }));
    const r = c.solve(null);
    expect('reason' in r && r.reason).toBe('too-few-samples');
    expect('reason' in r && r.message).toMatch(/too few samples/);
  });

  it('one orientation, held still for a minute', () => {
    const c = calibrate(tumble({ seed: 9, seconds: 0, hz: 50, fieldUt: 50, distortion: d, holdS: 60, holdAt: [20, 10, 5] }));
    expect(c.buffer.size).toBeLessThanOrEqual(2); // the accelerometer gate keeps the first attitude and the held one
    expect('reason' in c.solve(null)).toBe(true);
  });

  it('a fit whose field strength is far from the WMM at the position is refused', () => {
    const c = calibrate(tumble({ seed: 10, seconds: 40, hz: 10, fieldUt: 30, distortion: d }));
    const r = c.solve(50);
    expect('reason' in r && r.reason).toBe('out-of-bounds');
    expect('reason' in r && r.message).toMatch(/expected here/);
  });
});

describe('background calibration in the engine', () => {
  it('30 s of tumbling then holding still: the heading comes out within 1° RMS of the truth with no calibration given', () => {
    const model = nodeMagneticModel();
    const when = Date.UTC(2026, 5, 1);
    const f = model.fieldAt(60.17, 24.94, 0, when);
    const d = randomDistortion(21, 80);
    const hold: [number, number, number] = [137, 4, -3];
    const rows = tumble({
      seed: 21,
      seconds: 30,
      hz: 10,
      fieldUt: f.totalIntensityUt,
      inclinationDeg: f.inclinationDeg,
      declinationDeg: f.declinationDeg,
      distortion: d,
      holdS: 20,
      holdAt: hold,
    });
    const e = new CompassEngine({}, model);
    e.position(60.17, 24.94, 0, when);
    const truth = trueHeadingOf(attitude(...hold), referenceDevice('screen-up', 0))!;
    const errs: number[] = [];
    for (const r of rows) {
      // The accelerometer at 60 Hz, the magnetometer at 10 Hz, as in Chrome.
      for (let k = 0; k < 6; k++) e.accelerometer(r.tMs - 100 + k * (100 / 6), r.acc[0], r.acc[1], r.acc[2]);
      e.magnetometer(r.tMs, r.raw[0], r.raw[1], r.raw[2]);
      if (r.tMs > 1000 + 32_000 && e.state.headingDeg !== null) errs.push(headingError(e.state.headingDeg, truth));
    }
    expect(e.state.calibration).not.toBe('none');
    expect(e.state.calibrationVersion).toBeGreaterThan(0);
    const rms = Math.sqrt(errs.reduce((a, b) => a + b * b, 0) / errs.length);
    console.log(
      `tumble then hold: ${errs.length} readings, RMS ${rms.toFixed(2)}°, calibration ${e.state.calibration}, fit error ${e.calibration.fitErrorPercent.toFixed(2)}%, solver ${e.calibration.solver}`,
    );
    expect(errs.length).toBeGreaterThan(150);
    expect(rms).toBeLessThan(1);
  });
});

describe('background calibration: promotion', () => {
  it('a quiet phone turned once through 110 evenly spread orientations ends "good", not stuck at its early provisional fit', () => {
    // A low-noise magnetometer (±0.03 µT) and a plain hard iron: the first fit, from a quarter of
    // the sphere, is already exact, so no later fit is "clearly better" on error alone; the
    // coverage is what makes it good. Ten noise draws, as ten users would turn it.
    const model = nodeMagneticModel();
    const when = Date.UTC(2026, 5, 1);
    const f = model.fieldAt(52.52, 13.405, 0, when);
    const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
    const offsetUt = [35, -20, 60];
    const n = 110;
    // The same lattice of orientations the e2e guided-calibration test turns the phone through.
    const orientation = (i: number): M3 => {
      const { up, north } = latticeOrientation(i, n);
      const east = [north[1] * up[2] - north[2] * up[1], north[2] * up[0] - north[0] * up[2], north[0] * up[1] - north[1] * up[0]];
      // world = R · device, so R's rows are the world's east, north and up in device axes.
      return [...east, ...north, ...up] as M3;
    };
    for (let draw = 0; draw < 10; draw++) {
      const noise = rng(100 + draw);
      const e = new CompassEngine({}, model);
      e.position(52.52, 13.405, 0, when);
      let tMs = 0;
      for (let i = 0; i < n; i++) {
        const { mag, acc } = readings(orientation((i + draw * 37) % n), field);
        // About 0.12 s in each orientation: the accelerometer at 60 Hz, the magnetometer at 10 Hz.
        for (let k = 0; k < 7; k++) {
          tMs += 17;
          e.accelerometer(tMs, acc[0], acc[1], acc[2]);
          if (k % 6 === 0)
            e.magnetometer(
              tMs,
              mag[0] + offsetUt[0] + 0.03 * (2 * noise.uniform() - 1),
              mag[1] + offsetUt[1] + 0.03 * (2 * noise.uniform() - 1),
              mag[2] + offsetUt[2] + 0.03 * (2 * noise.uniform() - 1),
            );
        }
      }
      expect(e.state.calibrationCoverage).toBeGreaterThan(0.5);
      expect(e.state.calibration).toBe('good');
      const c = e.calibration.offsetUt;
      expect(Math.hypot(c[0] - offsetUt[0], c[1] - offsetUt[1], c[2] - offsetUt[2])).toBeLessThan(0.2);
    }
  });
});

describe("calibration replacement by shape (a stored calibration meets today's room)", () => {
  // The phone's iron, and the calibration that was fitted for it somewhere with a 48 µT field.
  const d = randomDistortion(77, 60);
  const stored = (() => {
    const c = calibrate(tumble({ seed: 77, seconds: 40, hz: 10, fieldUt: 48, distortion: d }));
    const r = c.solve(null);
    if ('reason' in r) throw new Error(r.message);
    return toCalibration(r);
  })();

  it("is kept in a room whose field is 15% weaker: its shape still fits, only the strength is the place's", () => {
    // A quarter of the sphere, tumbled in a 41 µT room: a candidate fit from it is no better
    // founded, and the stored one, its radius refitted to today's samples, fits them as well.
    const c = new Calibrator();
    c.adopt(stored, 0);
    const rows = tumble({ seed: 78, seconds: 12, hz: 10, fieldUt: 41, distortion: d });
    let replaced = 0;
    for (const r of rows) {
      c.add(r.tMs, r.raw[0], r.raw[1], r.raw[2], r.acc[0], r.acc[1], r.acc[2]);
      if (c.step(r.tMs, null)) replaced++;
    }
    const off = c.current!.offsetUt;
    console.log(
      `stored calibration in a weaker room: replaced ${replaced} times; offset now ${Math.hypot(off[0] - d.offsetUt[0], off[1] - d.offsetUt[1], off[2] - d.offsetUt[2]).toFixed(2)} µT from the truth`,
    );
    // Whatever replaced it must be as right as what it replaced: the offset stays within 1 µT.
    expect(Math.hypot(off[0] - d.offsetUt[0], off[1] - d.offsetUt[1], off[2] - d.offsetUt[2])).toBeLessThan(1);
    expect(c.current!.quality).toBe('good');
  });

  it('a hard iron that moved 9 µT since (a magnetic cover): an offset-only update from a phone only turned about the vertical finds the horizontal part, and the heading comes right', () => {
    const moved = { ...d, offsetUt: [d.offsetUt[0] + 6, d.offsetUt[1] - 6, d.offsetUt[2] + 3] as [number, number, number] };
    const model = nodeMagneticModel();
    const when = Date.UTC(2026, 5, 1);
    const f = model.fieldAt(45.19, 5.73, 0, when);
    const field = worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt);
    const e = new CompassEngine({ axisMode: 'screen-up' }, model);
    e.position(45.19, 5.73, 0, when);
    e.setCalibration(stored);
    const r = rng(9);
    const errs: number[] = [];
    // Two minutes of a phone held flat (tilted a few degrees) and turned round and round, no gyroscope.
    for (let k = 0; k < 120 * 50; k++) {
      const tMs = 1000 + k * 20,
        tS = k / 50;
      const att = attitude(40 * tS, 4 * Math.sin(tS), 3 * Math.cos(tS / 1.3));
      const { mag, acc } = readings(att, field);
      // raw = W·b + V
      const w = moved.softIron,
        v = moved.offsetUt;
      const raw = [0, 1, 2].map((i) => w[i * 3] * mag[0] + w[i * 3 + 1] * mag[1] + w[i * 3 + 2] * mag[2] + v[i] + 0.4 * r.normal());
      e.accelerometer(tMs, acc[0], acc[1], acc[2]);
      e.magnetometer(tMs, raw[0], raw[1], raw[2]);
      if (tS > 100 && e.state.headingDeg !== null) errs.push(headingError(e.state.headingDeg, trueHeadingOf(att, referenceDevice('screen-up', 0))!));
    }
    const c = e.calibration.offsetUt;
    const horizontalErr = Math.hypot(c[0] - moved.offsetUt[0], c[1] - moved.offsetUt[1]);
    const rms = Math.sqrt(errs.reduce((a, b) => a + b * b, 0) / errs.length);
    console.log(
      `moved hard iron, planar turns: offset now ${horizontalErr.toFixed(2)} µT off in the plane (was ${Math.hypot(6, 6).toFixed(1)}), heading RMS in the last 20 s ${rms.toFixed(2)}°`,
    );
    expect(horizontalErr).toBeLessThan(2);
    expect(rms).toBeLessThan(4);
  });
});

describe('a first calibration (issue #13)', () => {
  // 12 s of slow tumbling at 10 Hz: a few dozen samples from a part of the sphere, 0.4 µT of noise.
  const run = (offsetUt: number) => {
    const d: Distortion = { offsetUt: [offsetUt * 0.6, -offsetUt * 0.48, offsetUt * 0.64], softIron: [1, 0, 0, 0, 1, 0, 0, 0, 1] };
    const c = new Calibrator();
    let adopted = 0;
    for (const r of tumble({ seed: 91, seconds: 12, hz: 10, fieldUt: 24, inclinationDeg: -60, distortion: d })) {
      c.add(r.tMs, r.raw[0], r.raw[1], r.raw[2], r.acc[0], r.acc[1], r.acc[2]);
      if (c.step(r.tMs, null)) adopted++;
    }
    return { c, adopted, samples: c.buffer.size };
  };

  it('a magnetometer the system already calibrates (no offset) gets none: a fit from a few dozen noisy samples would put a noise-sized offset there', () => {
    const { c, samples } = run(0);
    console.log(`no offset, ${samples} samples: ${c.current ? `adopted an offset of ${Math.hypot(...c.current.offsetUt).toFixed(2)} µT` : 'no calibration'}`);
    expect(samples).toBeGreaterThanOrEqual(30);
    expect(c.current).toBeNull();
  });

  it('one with a 30 µT hard iron gets one from the same samples', () => {
    const { c } = run(30);
    expect(c.current).not.toBeNull();
    const v = c.current!.offsetUt;
    expect(Math.hypot(v[0] - 18, v[1] + 14.4, v[2] - 19.2)).toBeLessThan(1.5);
  });
});
