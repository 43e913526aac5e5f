import { describe, expect, it } from 'vitest';
import { createWorkerState, handle } from '../../src/worker/handle';
import { PROTOCOL_VERSION, READING_STRIDE, ReadingKind } from '../../src/protocol/messages';
import { nodeMagneticModel } from '../../src/node/node-model';
import { attitude, headingError, readings, trueHeadingOf, worldField } from '../../src/sim/scenario';

describe('worker handle()', () => {
  it('answers the handshake and refuses another protocol version', () => {
    const ws = createWorkerState(nodeMagneticModel());
    expect(handle(ws, { type: 'hello', version: PROTOCOL_VERSION })).toEqual({ type: 'ready', version: PROTOCOL_VERSION });
    expect(handle(ws, { type: 'hello', version: 99 })?.type).toBe('error');
  });

  it('a batch of readings and a position give the true heading to draw', () => {
    const model = nodeMagneticModel();
    const ws = createWorkerState(model);
    const when = Date.UTC(2026, 5, 1);
    const f = model.fieldAt(52.52, 13.405, 0, when);
    handle(ws, { type: 'position', latDeg: 52.52, lonDeg: 13.405, altKm: 0, epochMs: when });
    const r = attitude(250, 4, 2);
    const { mag, acc } = readings(r, worldField(f.declinationDeg, f.inclinationDeg, f.totalIntensityUt));
    const n = 40;
    const buf = new Float64Array(n * READING_STRIDE);
    for (let i = 0; i < n; i++) {
      const kind = i % 2 ? ReadingKind.Magnetometer : ReadingKind.Accelerometer;
      const v = kind === ReadingKind.Magnetometer ? mag : acc;
      buf.set([kind, i * 10, v[0], v[1], v[2]], i * READING_STRIDE);
    }
    const reply = handle(ws, { type: 'readings', readings: buf, count: n });
    expect(reply?.type).toBe('state');
    if (reply?.type !== 'state') return;
    expect(reply.state.source).toBe('magnetometer');
    expect(reply.state.modelName).toBe('WMM2025');
    expect(headingError(reply.state.headingDeg, trueHeadingOf(r, [0, 1, 0])!)).toBeLessThan(1e-6);
    // Plain data only: it survives structured cloning unchanged.
    expect(structuredClone(reply.state)).toEqual(reply.state);
  });
});
