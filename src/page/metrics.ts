/**
 * Figures for `npm run bench`, gathered in the page only when its URL has `?metrics`:
 * reading → drawn latency, main-thread work per frame, and the time to the first heading.
 */
export interface PageMetrics {
  /** Reading timestamp → the state holding it applied to the DOM, ms. */
  latencyMs: number[];
  /** Reading timestamp → the start of the next animation frame after that, ms. */
  toFrameMs: number[];
  /** Reading timestamp → its event handler on the page (the browser's own delivery), ms. */
  deliveryMs: number[];
  /** Event handler → the state holding the reading applied to the DOM (this app's pipeline), ms. */
  pipelineMs: number[];
  /** Main-thread time spent in the app's handlers per animation frame, ms. */
  workPerFrameMs: number[];
  /** Time origin → first heading drawn, ms. */
  firstHeadingMs: number | null;
  workerRestarts: number;
}

const enabled = typeof location !== 'undefined' && new URLSearchParams(location.search).has('metrics');
const m: PageMetrics = { latencyMs: [], toFrameMs: [], deliveryMs: [], pipelineMs: [], workPerFrameMs: [], firstHeadingMs: null, workerRestarts: 0 };
if (enabled) (globalThis as Record<string, unknown>).__compassMetrics = m;

let workMs = 0;
const pendingReadingT: number[] = [];
const handledAt = new Map<number, number>();
const CAP = 20_000;

export const metrics = {
  enabled,
  /** Wraps a handler to count its time as main-thread work. */
  timed<A extends unknown[]>(fn: (...a: A) => void): (...a: A) => void {
    if (!enabled) return fn;
    return (...a: A) => {
      const t0 = performance.now();
      fn(...a);
      workMs += performance.now() - t0;
    };
  },
  /** A reading that moves the heading reached the page's handler. */
  received(readingTMs: number): void {
    if (!enabled || m.deliveryMs.length >= CAP) return;
    const now = performance.now();
    m.deliveryMs.push(now - readingTMs);
    handledAt.set(readingTMs, now);
  },
  applied(readingTMs: number): void {
    if (!enabled || m.latencyMs.length >= CAP) return;
    const now = performance.now();
    m.latencyMs.push(now - readingTMs);
    const at = handledAt.get(readingTMs);
    if (at !== undefined) m.pipelineMs.push(now - at);
    handledAt.clear();
    pendingReadingT.push(readingTMs);
  },
  /** At the start of an animation frame's callback (before this frame's paint). */
  frame(frameWorkMs: number): void {
    if (!enabled) return;
    const now = performance.now();
    for (const t of pendingReadingT) m.toFrameMs.push(now - t);
    pendingReadingT.length = 0;
    if (m.workPerFrameMs.length < CAP) m.workPerFrameMs.push(workMs + frameWorkMs);
    workMs = 0;
  },
  firstHeading(): void {
    if (enabled && m.firstHeadingMs === null) m.firstHeadingMs = performance.now();
  },
  restarted(n: number): void {
    m.workerRestarts = n;
  },
};
