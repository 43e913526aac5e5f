/**
 * Picks the best compass this browser has. All candidates start at once (a phone without a
 * magnetometer should not wait for it to time out before trying the next), and the best-ranked
 * one that delivers wins; the others are stopped. Until a winner is chosen no reading reaches
 * the engine, so two sources never fight over the heading.
 */
import { startAbsoluteOrientationSource, absoluteOrientationAvailable } from './absolute-orientation-source';
import { magnetometerAvailable, startMagnetometerSource } from './magnetometer-source';
import { absoluteEventAvailable, startAbsoluteEventSource, startWebkitSource, webkitAvailable, webkitNeedsPermission } from './orientation-event-sources';
import { FAILURE_RANK, type ReadingSink, type RunningSource, type SourceHooks, SourceFailure, type SourceId, type StartSource } from './source';

export interface Candidate {
  id: SourceId;
  start: StartSource;
}

/** The sources this browser seems to have, best first (the order). */
export function detectCandidates(): Candidate[] {
  const c: Candidate[] = [];
  if (magnetometerAvailable()) c.push({ id: 'magnetometer', start: startMagnetometerSource });
  if (absoluteOrientationAvailable()) c.push({ id: 'absolute-orientation', start: startAbsoluteOrientationSource });
  if (absoluteEventAvailable()) c.push({ id: 'deviceorientationabsolute', start: startAbsoluteEventSource });
  if (webkitAvailable()) c.push({ id: 'webkit', start: startWebkitSource });
  return c;
}

/** iOS: the one source there must be started from a tap. */
export const needsTap = (c: Candidate[]) => c.some((x) => x.id === 'webkit') && webkitNeedsPermission();

export interface Choice {
  source: RunningSource;
  /** Why the better-ranked sources were not used. */
  passedOver: SourceFailure[];
}

/**
 * After a source fails or every source failed (a sensor gone, readings null for seconds), the
 * next tries are this far apart, then every last one: a sensor that comes back is used within
 * seconds, and a phone without one costs a few sensor constructors every 5 s.
 */
export const RETRY_BACKOFF_MS: readonly number[] = [1000, 2000, 4000, 5000];
export const retryDelayMs = (attempt: number): number => RETRY_BACKOFF_MS[Math.min(attempt, RETRY_BACKOFF_MS.length - 1)];

/** Only the user can undo a refused permission or a policy (site settings, then a reload): trying again cannot help. */
export const worthRetrying = (f: SourceFailure): boolean => f.kind !== 'denied' && f.kind !== 'policy';

export const NO_SENSOR = () => new SourceFailure('unavailable', 'No compass sensor on this device: the compass needs a phone or tablet with one.');

/**
 * The most useful failure to show: one the user can fix (a refused permission, a policy)
 * beats one they cannot; sensors that all fail to start or to read mean there is none.
 */
export function mostActionable(failures: SourceFailure[]): SourceFailure {
  let best: SourceFailure | null = null;
  for (const f of failures) if (!best || FAILURE_RANK[f.kind] < FAILURE_RANK[best.kind]) best = f;
  return best && (best.kind === 'denied' || best.kind === 'policy') ? best : NO_SENSOR();
}

export async function chooseSource(candidates: Candidate[], hooks: SourceHooks): Promise<Choice> {
  let chosen: SourceId | null = null;
  const attempts = candidates.map((c) => {
    let last: Parameters<ReadingSink> | null = null;
    const sink: ReadingSink = (...r) => {
      if (chosen === c.id) hooks.sink(...r);
      else last = r;
    };
    const onFault = (f: SourceFailure) => {
      if (chosen === c.id) hooks.onFault(f);
    };
    return c.start({ sink, onFault }).then(
      (source) => ({
        ok: true as const,
        source,
        replay: () => {
          if (last) hooks.sink(...last);
        },
      }),
      (err: unknown) => ({ ok: false as const, failure: err instanceof SourceFailure ? err : new SourceFailure('unavailable', String(err)) }),
    );
  });
  const passedOver: SourceFailure[] = [];
  for (let i = 0; i < attempts.length; i++) {
    const a = await attempts[i];
    if (!a.ok) {
      passedOver.push(a.failure);
      continue;
    }
    chosen = candidates[i].id;
    a.replay(); // the reading that proved it works
    for (const later of attempts.slice(i + 1))
      void later.then((x) => {
        if (x.ok) x.source.stop();
      });
    return { source: a.source, passedOver };
  }
  throw mostActionable(passedOver);
}
