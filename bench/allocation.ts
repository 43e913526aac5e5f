/**
 * What the engine's per-reading path allocates, for `npm run bench`: bytes allocated per reading
 * over a million readings after warm-up, counted as the heap's growth plus what every garbage
 * collection in between freed (v8's GCProfiler), and how many collections ran. Nothing allocated
 * means no growth and no collection. A figure, never pass/fail.
 *
 * The loops here allocate nothing of their own: the sink is a local (a module-level `let` holding
 * a double is a box per store), and the readings come from Float64Arrays as a host's do.
 */
import { GCProfiler, getHeapStatistics } from 'node:v8';
import { CompassEngine, type MagneticModel } from '../src/core';

type Report = (name: string, value: string) => void;

const READINGS = 1_000_000;
const WARM_UP = 200_000;

/**
 * Bytes allocated while `run` runs, and the collections that ran meanwhile; the least of three
 * runs, as the bench's other figures are the best of a few (a run that starts before the compiler
 * has finished with its loop counts the boxes unoptimised code makes).
 */
function allocatedWhile(run: () => number): { bytes: number; collections: number; sink: number } {
  let best = once(run);
  for (let k = 0; k < 2; k++) {
    const r = once(run);
    best = r.bytes < best.bytes ? { ...r, sink: r.sink + best.sink } : { ...best, sink: r.sink + best.sink };
  }
  return best;
}

function once(run: () => number): { bytes: number; collections: number; sink: number } {
  const profiler = new GCProfiler();
  profiler.start();
  const before = getHeapStatistics().used_heap_size;
  const sink = run();
  const after = getHeapStatistics().used_heap_size;
  const { statistics } = profiler.stop();
  let freed = 0;
  for (const gc of statistics) freed += gc.beforeGC.heapStatistics.usedHeapSize - gc.afterGC.heapStatistics.usedHeapSize;
  return { bytes: after - before + freed, collections: statistics.length, sink };
}

/** A steady walk's readings: the attitude turns slowly (so background calibration keeps few samples), µT and m/s². */
function steadyReadings(mags: Float64Array[], accs: Float64Array[]) {
  return { mag: (i: number) => mags[(i >> 6) & 1023], acc: (i: number) => accs[(i >> 6) & 1023] };
}

export function allocationFigures(report: Report, model: MagneticModel, mags: Float64Array[], accs: Float64Array[]): number {
  let sinkAll = 0;
  const { mag, acc } = steadyReadings(mags, accs);
  const paths: Array<[string, (e: CompassEngine, n: number, t0: number) => number]> = [
    [
      'tilt compass: one magnetometer + one accelerometer reading',
      (e, n, t0) => {
        let sink = 0;
        for (let i = 0, t = t0; i < n; i++, t += 20) {
          const a = acc(i),
            m = mag(i);
          e.accelerometer(t, a[0], a[1], a[2]);
          e.magnetometer(t, m[0], m[1], m[2]);
          sink += e.state.magneticHeadingDeg ?? 0;
        }
        return sink;
      },
    ],
    [
      'gyroscope fused: one magnetometer + one accelerometer + one gyroscope reading',
      (e, n, t0) => {
        let sink = 0;
        for (let i = 0, t = t0; i < n; i++, t += 20) {
          const a = acc(i),
            m = mag(i);
          e.gyroscope(t, 0.001, -0.002, 0.01);
          e.accelerometer(t, a[0], a[1], a[2]);
          e.magnetometer(t, m[0], m[1], m[2]);
          sink += e.state.magneticHeadingDeg ?? 0;
        }
        return sink;
      },
    ],
    [
      'default path: one platform orientation + one gyroscope reading',
      (e, n, t0) => {
        let sink = 0;
        for (let i = 0, t = t0; i < n; i++, t += 16) {
          const h = ((i >> 6) & 1023) * 0.006;
          e.gyroscope(t, 0.001, -0.002, 0.003);
          e.orientationQuaternion(t, 0, 0, Math.sin(-h / 2), Math.cos(-h / 2), 'absolute-orientation');
          sink += e.state.magneticHeadingDeg ?? 0;
        }
        return sink;
      },
    ],
  ];
  // The measure's floor: a loop of the same shape that allocates nothing should read 0 with no collection.
  const scratch = new Float64Array(3);
  const nothing = (n: number) => {
    let sink = 0;
    for (let i = 0; i < n; i++) {
      const m = mag(i);
      scratch[i % 3] = m[0] * 0.5;
      sink += Math.sqrt(scratch[0] * scratch[0] + scratch[1] * scratch[1]);
    }
    return sink;
  };
  for (let k = 0; k < 5; k++) sinkAll += nothing(WARM_UP / 5);
  const floor = allocatedWhile(() => nothing(READINGS));
  sinkAll += floor.sink;
  report(
    `engine allocation, the measure's floor (a loop that allocates nothing): bytes per step over ${READINGS / 1e6} M steps (garbage collections meanwhile)`,
    `${(floor.bytes / READINGS).toFixed(1)} (${floor.collections})`,
  );

  // Background calibration off, and on for the tilt compass (where its sample gate runs on every reading).
  for (const [name, run, background] of [...paths.map(([n, r]) => [n, r, false] as const), [paths[0][0], paths[0][1], true] as const]) {
    {
      const e = new CompassEngine({ backgroundCalibration: background }, model);
      e.position(60.2, 24.6, 0, Date.UTC(2026, 0, 1));
      // Several calls, so that the loop itself runs optimised (unoptimised code boxes every double it makes).
      for (let k = 0; k < 5; k++) sinkAll += run(e, WARM_UP / 5, (k * WARM_UP * 20) / 5);
      let t0 = WARM_UP * 20;
      const r = allocatedWhile(() => {
        const sink = run(e, READINGS, t0);
        t0 += READINGS * 20;
        return sink;
      });
      sinkAll += r.sink;
      report(
        `engine allocation, ${name}${background ? ', background calibration on' : ''}: bytes allocated per step over ${READINGS / 1e6} M steps after warm-up (garbage collections meanwhile)`,
        `${(r.bytes / READINGS).toFixed(1)} (${r.collections})`,
      );
    }
  }
  return sinkAll;
}
