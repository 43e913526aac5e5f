/**
 * What every sensor adapter shares: readings go to one sink in the protocol's units and
 * frames, a start either delivers a first reading or fails with a reason a person can act on,
 * and a source that stops later says so.
 */
import type { ReadingKind, SensorSourceId } from '../protocol/messages';

/** A sensor source, as the engine names it (core/engine-state.ts is its one home). */
export type SourceId = SensorSourceId;

/** (kind, tMs on the performance.now() clock, up to four values) */
export type ReadingSink = (kind: ReadingKind, tMs: number, a: number, b: number, c: number, d: number) => void;

/** Why a source could not start, most actionable first (the page reports the best of them). */
export type FailureKind = 'denied' | 'policy' | 'unreadable' | 'unavailable' | 'no-readings';
export const FAILURE_RANK: Record<FailureKind, number> = { denied: 0, policy: 1, unreadable: 2, 'no-readings': 3, unavailable: 4 };

export class SourceFailure extends Error {
  constructor(
    readonly kind: FailureKind,
    message: string,
  ) {
    super(message);
  }
}

export interface RunningSource {
  readonly id: SourceId;
  stop(): void;
}

export interface SourceHooks {
  sink: ReadingSink;
  /** Called when a running source fails later (stopped, permission revoked). */
  onFault(failure: SourceFailure): void;
}

/** Starts a source; resolves once its first usable reading has gone to the sink. */
export type StartSource = (hooks: SourceHooks) => Promise<RunningSource>;

/** A source is given this long to deliver its first reading. */
export const FIRST_READING_TIMEOUT_MS = 3000;

/** Explains a sensor error (a DOMException from the constructor or the `error` event). */
export function sensorFailure(label: string, err: unknown): SourceFailure {
  const e = err as { name?: string; message?: string } | undefined;
  switch (e?.name) {
    case 'NotAllowedError':
      return new SourceFailure(
        'denied',
        `Permission to use the ${label} was refused. Allow motion sensors for this site in the browser's site settings, then reload.`,
      );
    case 'SecurityError':
      return new SourceFailure(
        'policy',
        `This page is not allowed to use the ${label} (blocked by the site's Permissions-Policy or an insecure connection). Open the app at its own HTTPS address.`,
      );
    case 'NotReadableError':
      return new SourceFailure('unreadable', `The ${label} could not be started. It may be missing, or another app may be using it.`);
    default:
      return new SourceFailure('unavailable', `The ${label} failed: ${e?.message ?? String(err)}.`);
  }
}
