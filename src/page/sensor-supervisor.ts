/**
 * Keeps a compass source running: picks one (sensors/choose-source.ts), says which path runs
 * and whether the gyroscope is fused, restarts a source that has gone quiet, and after a fault
 * or a start that found nothing tries again with backoff until a source reads, so a sensor that
 * comes back is used again (only a refusal the user must undo ends the trying). The heading is
 * blanked the moment the sensor is found silent, and stays blank until it reads again. The
 * page's readings pass through it only to prove the sensor is alive.
 */
import { metrics } from './metrics';
import { ReadingKind } from '../protocol/messages';
import { type Candidate, NO_SENSOR, chooseSource, detectCandidates, needsTap, retryDelayMs, worthRetrying } from '../sensors/choose-source';
import { type ReadingSink, type RunningSource, SourceFailure, type SourceId } from '../sensors/source';
import type { StatusBoard } from './status-board';

export const SOURCE_NAMES: Record<SourceId, string> = {
  magnetometer: 'Magnetometer + accelerometer',
  'absolute-orientation': 'Phone orientation sensor',
  deviceorientationabsolute: 'Device orientation',
  webkit: 'iOS compass',
};

/** No heading-moving reading for this long while visible: the sensor has gone quiet. */
export const SENSOR_SILENT_MS = 2500;
/** A quiet sensor is restarted at most this often. */
const RESTART_EVERY_MS = 10_000;
/**
 * While a worse source runs than the browser offers (the magnetometer failed and the orientation
 * sensor took over), the better ones are tried again after these delays, then every last one: a
 * magnetometer that comes back replaces the platform's heading within seconds.
 */
export const UPGRADE_DELAYS_MS: readonly number[] = [2000, 5000, 15_000];
/** Said, after a source has run, when none answers now: the device has one, so it is not "no compass sensor". */
export const SENSOR_LOST = 'The compass sensor stopped answering. Trying again…';
export const POSE_HINT = 'Hold the phone flat, or upright to aim the camera.';
/** Between flat and upright (tilt from flat, degrees): where the hint is worth showing. */
const BETWEEN_POSES_DEG: [number, number] = [30, 60];

export interface SupervisorElements {
  source: HTMLElement;
  flagTip: HTMLElement;
  start: HTMLButtonElement;
}
export interface SupervisorHooks {
  /** The readings go here. */
  sink: ReadingSink;
  /** The drawn heading is no longer fed: blank it, and keep it blank (whatever the worker still sends) until live(). */
  stale(): void;
  /** The sensor reads again: the next state may be drawn. */
  live(): void;
  started(source: RunningSource): void;
}

export class SensorSupervisor {
  running: RunningSource | null = null;
  private lastReadingMs = performance.now();
  private lastRestartMs = -Infinity;
  private silent = false;
  private shownFused: boolean | null = null;
  private hinting = false;
  /** A source has run since the page opened: a later failure is a sensor lost, not a device without one. */
  private hadSource = false;
  private choosing = false;
  private retryAttempt = 0;
  private retryTimer: ReturnType<typeof setTimeout> | null = null;
  private upgradeTimer: ReturnType<typeof setTimeout> | null = null;
  private upgradeAttempt = 0;
  /** Which start's source may send readings (see start()). */
  private generation = 0;
  /** Better sources are being tried beside the running one. */
  private upgrading = false;
  /** The sources this browser offers, as last detected. */
  candidates: SourceId[] = [];
  /** Why no source runs (the header says it), or null while one runs or is being started. */
  failure: string | null = null;

  constructor(
    private readonly el: SupervisorElements,
    private readonly board: StatusBoard,
    private readonly hooks: SupervisorHooks,
    private readonly detect: () => Candidate[] = detectCandidates,
  ) {
    document.addEventListener('visibilitychange', () => {
      // Hidden pages get no readings: that is not a sensor failure.
      if (document.visibilityState === 'visible') this.lastReadingMs = performance.now();
    });
  }

  /** Every reading pushed (a ReadingSink): only one that moves the heading proves the compass alive. */
  readonly noteReading: ReadingSink = (kind, tMs) => {
    if (kind === ReadingKind.Screen || kind === ReadingKind.Accelerometer || kind === ReadingKind.Gyroscope || kind === ReadingKind.Course) return;
    this.lastReadingMs = performance.now();
    metrics.received(tMs);
    if (this.silent) {
      this.silent = false;
      this.board.say('sensor', null);
      this.hinting = false;
      this.hooks.live();
    }
  };

  /** The hint about how to hold the phone, only when the pose calls for it: between flat and upright, or pointing at the sky. */
  poseHint(st: { tiltDeg: number; noHeadingReason: string | null }): void {
    if (this.silent || !this.running) return;
    const up = Math.min(st.tiltDeg, 180 - st.tiltDeg);
    const want = st.noHeadingReason === 'vertical-axis' || (up > BETWEEN_POSES_DEG[0] && up < BETWEEN_POSES_DEG[1]);
    if (want === this.hinting) return;
    this.hinting = want;
    this.board.say('sensor', want ? POSE_HINT : null);
  }

  /** The top line: which path runs, and whether the gyroscope is fused into it. */
  showFused(fused: boolean): void {
    if (!this.running || fused === this.shownFused) return;
    this.shownFused = fused;
    this.el.source.textContent = `${SOURCE_NAMES[this.running.id]}${fused ? ' + gyroscope' : ''}`;
  }

  start(): void {
    if (this.choosing || this.running) return;
    if (this.retryTimer !== null) {
      clearTimeout(this.retryTimer);
      this.retryTimer = null;
    }
    this.lastRestartMs = performance.now();
    if (!isSecureContext) {
      this.failed(new SourceFailure('policy', 'The compass sensors need a secure connection: open this app at its https:// address.'));
      return;
    }
    const candidates = this.detect();
    this.candidates = candidates.map((c) => c.id);
    if (candidates.length === 0) {
      this.failed(NO_SENSOR());
      return;
    }
    const gen = ++this.generation;
    const hooks = this.hooksWhile(() => gen);
    const begin = () => {
      this.choosing = true;
      return chooseSource(candidates, hooks).then(
        ({ source }) => {
          this.choosing = false;
          this.started(source);
        },
        (f) => {
          this.choosing = false;
          this.failed(f);
        },
      );
    };
    if (needsTap(candidates) && !this.running) {
      // iOS asks for motion access only from a tap, so the tap starts the compass.
      const button = this.el.start;
      button.hidden = false;
      this.board.say('sensor', 'Tap “Start compass” to allow the compass.');
      button.onclick = () => {
        button.hidden = true;
        this.board.say('sensor', 'Starting…');
        void begin();
      };
      return;
    }
    // A restart or a retry keeps what the line says (stopped, trying again) rather than flicker.
    if (!this.hadSource && this.retryAttempt === 0) this.board.say('sensor', 'Looking for a compass sensor…');
    void begin();
  }

  /** Called every frame: a source quiet while the page is visible is said so and restarted. */
  check(nowMs: number): void {
    if (!this.running || document.visibilityState !== 'visible' || nowMs - this.lastReadingMs <= SENSOR_SILENT_MS) return;
    if (!this.silent) {
      this.silent = true;
      this.hooks.stale();
      this.board.say('sensor', 'The compass sensor stopped sending readings. Restarting it…');
    }
    if (nowMs - this.lastRestartMs > RESTART_EVERY_MS) {
      this.cancelUpgrade();
      this.running.stop();
      this.running = null;
      this.start();
    }
  }

  /** The next try, later each time (retryDelayMs), unless one is already due. */
  private retryLater(): void {
    if (this.retryTimer !== null) return;
    this.retryTimer = setTimeout(
      () => {
        this.retryTimer = null;
        this.start();
      },
      retryDelayMs(this.retryAttempt++),
    );
  }

  private started(s: RunningSource): void {
    this.running = s;
    this.failure = null;
    this.shownFused = null;
    this.lastReadingMs = performance.now();
    this.showFused(false);
    // The flag that unlocks the raw magnetometer is worth a mention, never a requirement.
    this.el.flagTip.hidden = s.id === 'magnetometer' || !('AbsoluteOrientationSensor' in window);
    this.silent = false;
    this.hinting = false;
    this.hadSource = true;
    this.retryAttempt = 0;
    this.board.say('sensor', null);
    this.hooks.live();
    this.hooks.started(s);
    this.cancelUpgrade();
    this.upgradeAttempt = 0;
    this.scheduleUpgrade();
  }

  /**
   * A source's hooks, passing its readings and faults only while `gen()` is the current
   * generation: a source replaced (by a restart, or by a better one come back) is stopped, and
   * whatever it still sends is not used.
   */
  private hooksWhile(gen: () => number): { sink: ReadingSink; onFault: (f: SourceFailure) => void } {
    return {
      sink: (...r) => {
        if (this.generation === gen()) this.hooks.sink(...r);
      },
      onFault: (f) => {
        if (this.generation === gen()) this.fault(f);
      },
    };
  }

  /** The sources better than the running one, as the browser offers them now (none when it runs the best). */
  private better(): Candidate[] {
    if (!this.running) return [];
    const all = this.detect();
    const i = all.findIndex((c) => c.id === this.running!.id);
    return i < 0 ? [] : all.slice(0, i);
  }

  private scheduleUpgrade(): void {
    if (this.upgradeTimer !== null || this.better().length === 0) return;
    const delay = UPGRADE_DELAYS_MS[Math.min(this.upgradeAttempt++, UPGRADE_DELAYS_MS.length - 1)];
    this.upgradeTimer = setTimeout(() => {
      this.upgradeTimer = null;
      void this.tryUpgrade();
    }, delay);
  }

  private cancelUpgrade(): void {
    if (this.upgradeTimer !== null) clearTimeout(this.upgradeTimer);
    this.upgradeTimer = null;
  }

  /**
   * Starts the better sources beside the running one; the first that reads replaces it. Until
   * then none of their readings reach the engine, so the two never fight over the heading, and a
   * better source that still fails costs nothing but the try.
   */
  private async tryUpgrade(): Promise<void> {
    const better = this.better();
    if (better.length === 0) return;
    if (this.choosing || this.upgrading || document.visibilityState !== 'visible' || needsTap(better)) {
      this.scheduleUpgrade();
      return;
    }
    // Nothing of theirs passes until one is promoted (gen then becomes the current generation).
    let gen = -1;
    const hooks = this.hooksWhile(() => gen);
    const was = this.running;
    this.upgrading = true;
    let source: RunningSource;
    try {
      source = (await chooseSource(better, hooks)).source;
    } catch {
      this.upgrading = false;
      this.scheduleUpgrade();
      return;
    }
    this.upgrading = false;
    if (this.running === was && was) was.stop();
    else if (this.running || this.choosing) {
      // Another source was started meanwhile (a restart): keep it.
      source.stop();
      this.scheduleUpgrade();
      return;
    }
    // (Or the running source failed meanwhile: the better one, which reads, takes over at once.)
    gen = ++this.generation;
    this.started(source);
  }

  private failed(e: unknown): void {
    this.cancelUpgrade();
    this.running = null;
    this.hooks.stale();
    const f = e instanceof SourceFailure ? e : NO_SENSOR();
    if (!worthRetrying(f) || !isSecureContext) {
      this.el.source.textContent = this.failure = f.kind === 'denied' ? 'Sensors not allowed' : 'Sensors blocked';
      this.board.say('sensor', f.message);
      return;
    }
    this.el.source.textContent = this.failure = this.hadSource ? 'Compass sensor lost' : 'No compass sensor';
    this.board.say('sensor', this.hadSource ? SENSOR_LOST : f.message);
    this.retryLater();
  }

  private fault(f: SourceFailure): void {
    this.cancelUpgrade();
    this.running?.stop();
    this.running = null;
    this.hooks.stale();
    if (!worthRetrying(f)) {
      this.failed(f);
      return;
    }
    this.board.say('sensor', `${f.message} Trying again…`);
    this.retryLater();
  }
}
