/**
 * The compass rose and its readout: DOM only. One north and one unit everywhere: the dial turns
 * so that its N is the north the digits are in, its numbers are in the digits' unit, every mark
 * sits at its bearing in that north, and the spoken line says what is drawn. The arithmetic here
 * is easing the drawn angle the short way round, and the bearing lock's offset.
 */
import { cardinal16, wrap180, wrap360 } from '../core';
import type { DrawState } from '../protocol/messages';
import { noHeadingWords } from './words';
import {
  ANGLE_UNITS,
  type AngleUnit,
  NORTH_NAME,
  NORTH_TAG,
  type NorthReference,
  backBearingDeg,
  formatAngle,
  formatSignedDeg as signed,
  formatTurn,
  inNorth,
  toUnit,
} from '../nav/units';
import { Announcer, NO_HEADING } from './announcer';
import { scaleLabels, scaleTicks } from './dial-scale';

const SVG = 'http://www.w3.org/2000/svg';
/** Radii in the rose's viewBox: the ticks' band, the numbers' ring (inside the ticks, outside the letters). */
const TICK_OUTER = 92,
  TICK_MAJOR = 80,
  TICK_MINOR = 86,
  LABEL_R = 67;

/** Whether a heading can be given in this north here: true and grid north need the declination (a position), grid also UTM. */
const northKnown = (north: NorthReference, declinationDeg: number | null, convergenceDeg: number | null) =>
  north === 'magnetic' || (declinationDeg !== null && (north === 'true' || convergenceDeg !== null));

const fmt = (v: number | null, digits = 2) => (v === null ? '' : v.toFixed(digits));

/** How a unit is said: "200 degrees", "3739 mils", "222 gon". */
const SPOKEN_UNIT: Record<AngleUnit, string> = { deg: 'degrees', 'mil-nato': 'mils', 'mil-6000': 'mils', 'mil-6300': 'streck', grad: 'gon' };

export interface RoseElements {
  dial: SVGGElement;
  ticks: SVGGElement;
  labels: SVGGElement;
  heading: HTMLElement;
  digits: HTMLElement;
  cardinal: HTMLElement;
  north: HTMLElement;
  details: HTMLElement;
  warnings: HTMLElement;
  bearing: HTMLElement;
  bearingMark: SVGElement;
  spoken: HTMLElement;
  destinationMark: SVGElement;
  sunMark: SVGElement;
  moonMark: SVGElement;
  level: SVGElement;
  bubble: SVGElement;
}

/** How numbers are shown: the unit, the north they are from, and what that north needs. */
export interface ReadingView {
  unit: AngleUnit;
  north: NorthReference;
  /** UTM convergence at the position, degrees, or null (no position, or beyond UTM). */
  convergenceDeg: number | null;
  /** A kept sun correction, added to every heading and named in the details; 0 for none. */
  correctionDeg: number;
  correctionNote: string | null;
  /** The first location fix is still coming: a north that needs it is "waiting", not missing. */
  positionPending: boolean;
}

/** Marks on the dial: true bearings, or null for none. */
export interface DialMarks {
  destinationDeg: number | null;
  sunDeg: number | null;
  moonDeg: number | null;
}

/** A kept bearing, in the north it was taken in. */
export interface LockedBearing {
  deg: number;
  north: 'true' | 'magnetic';
}

/** Text that turns with the dial but is kept upright: its rotation about its own position on the dial. */
interface Upright {
  turn: SVGTransform;
  x: number;
  y: number;
}

/** An element's one rotation, to be turned in place on every frame (no string, no allocation). */
function rotation(el: SVGGraphicsElement, x = 0, y = 0): SVGTransform {
  el.setAttribute('transform', `rotate(0 ${x} ${y})`);
  return el.transform.baseVal.getItem(0);
}

/** The dial's easing time constant, ms: a needle that follows a turn without jumping, and settles within a fifth of a second. */
const EASE_MS = 80;
/** A turn this small is drawn at once (see frame()), degrees. */
const SNAP_DEG = 0.05;

export class RoseView {
  private drawnDeg: number | null = null;
  private targetDeg: number | null = null;
  private locked: LockedBearing | null = null;
  private last: DrawState | null = null;
  private stale = false;
  /** The sensor is silent: states that still come (the accelerometer drives the worker) carry an old heading. */
  private held = false;
  private detailsText = '';
  private view: ReadingView = { unit: 'deg', north: 'true', convergenceDeg: null, correctionDeg: 0, correctionNote: null, positionPending: false };
  private marks: DialMarks = { destinationDeg: null, sunDeg: null, moonDeg: null };
  /** The north the dial's N points to now (the digits'); the marks are placed in it. */
  private dialNorth: NorthReference | null = null;
  private upright: Upright[] = [];
  private dialTurn: SVGTransform | null = null;
  private builtUnit: AngleUnit | null = null;
  readonly announcer: Announcer;

  /**
   * `requestFrame` is called whenever the dial has somewhere to turn to: the page draws frames
   * only while something moves (an animation loop that runs on a still dial keeps a phone's
   * compositor awake for nothing).
   */
  constructor(
    private readonly el: RoseElements,
    private readonly reducedMotion: boolean,
    private readonly requestFrame: () => void = () => {},
  ) {
    this.announcer = new Announcer(el.spoken);
    this.buildScale();
  }

  /** The heading on screen now (a kept sun correction included), and in which north; null when none is shown. */
  shown(): LockedBearing | null {
    const s = this.last;
    if (!s || this.stale) return null;
    const c = this.view.correctionDeg;
    if (s.headingDeg !== null) return { deg: wrap360(s.headingDeg + c), north: 'true' };
    if (s.magneticHeadingDeg !== null) return { deg: wrap360(s.magneticHeadingDeg + c), north: 'magnetic' };
    return null;
  }

  /** The last state from the worker. */
  state(): DrawState | null {
    return this.last;
  }

  /** Locks the bearing shown now, or releases the lock. Returns whether a bearing is locked. */
  toggleLock(): boolean {
    this.locked = this.locked ? null : this.shown();
    this.render();
    return this.locked !== null;
  }

  /** Locks a given bearing (from a link, or typed): true degrees, or magnetic. */
  lockBearing(b: LockedBearing | null): void {
    this.locked = b;
    this.render();
  }

  lockedBearing(): LockedBearing | null {
    return this.locked;
  }

  /** How numbers are shown; told on every state, drawn only when it changed. */
  setView(v: ReadingView): void {
    const o = this.view;
    if (
      o.unit === v.unit &&
      o.north === v.north &&
      o.convergenceDeg === v.convergenceDeg &&
      o.correctionDeg === v.correctionDeg &&
      o.correctionNote === v.correctionNote &&
      o.positionPending === v.positionPending
    )
      return;
    this.view = v;
    this.buildScale();
    this.render();
  }

  /** The dial's marks; told on every state, moved only when one changed. */
  setMarks(m: DialMarks): void {
    const o = this.marks;
    if (o.destinationDeg === m.destinationDeg && o.sunDeg === m.sunDeg && o.moonDeg === m.moonDeg) return;
    this.marks = m;
    this.renderMarks();
  }

  /** A bearing (true or magnetic) in the chosen north; in true north when the chosen one is not known here. */
  private inView(b: LockedBearing, s: DrawState): { deg: number; north: NorthReference } {
    const want = this.view.north;
    if (b.north === 'magnetic') {
      if (want === 'magnetic' || s.declinationDeg === null) return { deg: wrap360(b.deg), north: 'magnetic' };
      b = { deg: b.deg + s.declinationDeg, north: 'true' };
    }
    const d = inNorth(b.deg, want, s.declinationDeg, this.view.convergenceDeg);
    return d === null ? { deg: wrap360(b.deg), north: 'true' } : { deg: d, north: want };
  }

  /** "123° T", "2187 mil G": a bearing as the user reads it. */
  formatted(b: LockedBearing): string {
    const s = this.last;
    const v = s ? this.inView(b, s) : { deg: b.deg, north: b.north };
    return `${formatAngle(v.deg, this.view.unit)} ${NORTH_TAG[v.north]}`;
  }

  /** The unit numbers are shown in. */
  unit(): AngleUnit {
    return this.view.unit;
  }

  /** New state from the worker. */
  update(s: DrawState): void {
    this.last = s;
    if (!this.held) this.stale = false;
    this.render();
  }

  /**
   * The sensor went quiet (true): a heading that is not being measured is not shown, at once and
   * until it reads again (false) and a state made from its readings has come.
   */
  setStale(stale: boolean): void {
    this.held = stale;
    if (!stale || this.stale) return;
    this.stale = true;
    this.render();
  }

  /** Ticks and numbers in the unit, and the letters and numbers kept upright as the dial turns. */
  private buildScale(): void {
    const unit = this.view.unit;
    if (unit === this.builtUnit) return;
    this.builtUnit = unit;
    const ticks = scaleTicks(unit).map((t) => {
      const line = document.createElementNS(SVG, 'line');
      line.setAttribute('class', t.major ? 'tick major' : 'tick');
      line.setAttribute('x1', '0');
      line.setAttribute('x2', '0');
      line.setAttribute('y1', String(-TICK_OUTER));
      line.setAttribute('y2', String(t.major ? -TICK_MAJOR : -TICK_MINOR));
      line.setAttribute('transform', `rotate(${t.deg.toFixed(3)})`);
      return line;
    });
    this.el.ticks.replaceChildren(...ticks);
    const labels = scaleLabels(unit).map((l) => {
      const text = document.createElementNS(SVG, 'text');
      const a = (l.deg * Math.PI) / 180;
      text.setAttribute('class', 'num');
      text.setAttribute('x', (LABEL_R * Math.sin(a)).toFixed(2));
      text.setAttribute('y', (-LABEL_R * Math.cos(a)).toFixed(2));
      text.dataset.value = l.text;
      text.textContent = l.text;
      return text;
    });
    this.el.labels.replaceChildren(...labels);
    const cards = [...this.el.dial.querySelectorAll<SVGTextElement>('text.card')];
    this.upright = [...cards, ...labels].map((t) => {
      const x = Number(t.getAttribute('x') ?? 0),
        y = Number(t.getAttribute('y') ?? 0);
      return { turn: rotation(t, x, y), x, y };
    });
    if (this.drawnDeg !== null) this.turnDial(this.drawnDeg);
  }

  private render(): void {
    const s = this.last;
    const el = this.el;
    const h = el.heading.dataset;
    const shown = this.shown();
    const inView = shown && s ? this.inView(shown, s) : null;
    // The dial turns by the number shown, so the value under the pointer is the digits'.
    this.targetDeg = inView?.deg ?? null;
    if (inView) this.dialNorth = inView.north;
    if (this.targetDeg !== this.drawnDeg) this.requestFrame();
    h.trueHeading = this.stale || !s ? '' : fmt(s.headingDeg);
    h.magneticHeading = this.stale || !s ? '' : fmt(s.magneticHeadingDeg);
    h.declination = s ? fmt(s.declinationDeg) : '';
    h.source = shown === null || !s ? 'none' : s.source;
    h.accuracy = shown === null || !s || s.accuracyDeg === null ? '' : fmt(s.accuracyDeg, 1);
    h.fused = String(shown !== null && !!s?.fused);
    const digits = inView === null ? '---' : formatAngle(inView.deg, this.view.unit);
    el.digits.textContent = digits;
    h.shownNorth = inView?.north ?? '';
    h.dialNorth = this.dialNorth ?? '';
    // The north the number is from, named beside it (T, M, G).
    el.north.textContent = inView === null ? '' : NORTH_TAG[inView.north];
    h.shown = inView === null ? '' : toUnit(inView.deg, this.view.unit).toFixed(2);
    // The cardinal point in the same north as the digits.
    const cardinal = inView === null ? '' : cardinal16(inView.deg);
    el.cardinal.textContent = cardinal;
    el.dial.classList.toggle('no-heading', shown === null);
    this.renderLevel(s);
    if (!s) return;

    // With no heading just now, the north the dial was last in; with none at all, the chosen north
    // is still named when it is known here, so a missing heading (the accelerometer, say) is never
    // put down to a missing position.
    const northRef =
      inView?.north ?? this.dialNorth ?? (northKnown(this.view.north, s.declinationDeg, this.view.convergenceDeg) ? this.view.north : 'magnetic');
    const north =
      NORTH_NAME[northRef].replace(/^./, (c) => c.toUpperCase()) +
      (northRef === 'grid' && this.view.convergenceDeg !== null ? ` (convergence ${signed(this.view.convergenceDeg)})` : '');
    const pending = this.view.positionPending && s.declinationDeg === null;
    const decl =
      s.declinationDeg === null
        ? pending
          ? 'declination: waiting for the location'
          : 'declination unknown: no position'
        : `declination ${signed(s.declinationDeg)}${s.declinationSource === 'manual' ? ' (set by hand)' : ''}`;
    const parts = [north, decl];
    // The ± is in the header; said here only when the phone gives none.
    if (shown !== null && s.accuracyDeg === null) parts.push('accuracy not given by the phone');
    if (s.source === 'magnetometer') parts.push(`calibration ${s.calibration}`);
    else if (shown !== null && s.source !== 'gnss')
      parts.push(s.fused ? "the phone's compass, checked against the gyroscope" : "the phone's compass as it comes (no gyroscope)");
    if (s.declinationSource === 'wmm' && s.modelValidUntil) parts.push(`${s.modelName} until ${s.modelValidUntil.slice(0, 10)}`);
    if (this.view.correctionNote) parts.push(this.view.correctionNote);
    // The chosen north cannot be shown here (not: there is no heading just now).
    const known =
      this.view.north === 'magnetic'
        ? s.declinationDeg !== null || s.headingDeg === null
        : s.declinationDeg !== null && (this.view.north === 'true' || this.view.convergenceDeg !== null);
    if (!known && !pending)
      parts.push(
        this.view.north === 'grid' && s.declinationDeg !== null
          ? 'grid north needs a position inside UTM (80°S–84°N)'
          : `${NORTH_NAME[this.view.north]} needs a position`,
      );
    const details = parts.join(' · ');
    if (details !== this.detailsText) {
      // One unbreakable span per fact, so a narrow screen wraps between them, never inside a date.
      this.detailsText = details;
      el.details.replaceChildren(
        ...parts.flatMap((p, i) => {
          const span = document.createElement('span');
          span.className = 'fact';
          span.textContent = p;
          return i === 0 ? [span] : [' · ', span];
        }),
      );
    }

    const warn: string[] = [];
    let warnKey = '';
    const why = noHeadingWords(s.noHeadingReason);
    if (why) {
      warnKey = `no-heading-${s.noHeadingReason}`;
      warn.push(why);
    }
    if (s.noHeadingReason === 'disturbed-field') {
      warnKey = 'no-heading-disturbed';
      warn.push(`No heading: ${interferenceWhy(s)} Move away from metal, magnets and electronics; if it stays, calibrate.`);
    } else if (shown !== null && s.disturbed) {
      warnKey = 'disturbed';
      warn.push(`Magnetic interference: ${interferenceWhy(s)} Move away from metal, magnets and electronics.`);
    }
    if (shown !== null && s.accuracyDeg !== null && s.accuracyDeg > 15 && !s.disturbed) {
      warn.push(
        `Low accuracy (±${Math.round(s.accuracyDeg)}°): ${s.source === 'magnetometer' && s.calibration !== 'good' ? 'calibrate (Calibrate, below), ' : 'wave the phone in a figure eight, '}away from metal and electronics.`,
      );
    }
    if (s.modelOutOfRange && s.declinationSource === 'wmm') warn.push(`The magnetic model ${s.modelName ?? ''} does not cover today: update the app.`);
    const warnings = warn.join(' ');
    if (el.warnings.textContent !== warnings) el.warnings.textContent = warnings;

    this.renderBearing(s, shown);
    this.renderMarks();
    const spokenNorth = NORTH_NAME[northRef];
    const reading =
      inView === null
        ? NO_HEADING
        : `${Math.round(toUnit(inView.deg, this.view.unit)) % ANGLE_UNITS[this.view.unit].perTurn} ${SPOKEN_UNIT[this.view.unit]}, ${cardinal}, ${spokenNorth}`;
    this.announcer.setReading(reading, inView !== null, performance.now(), `${this.view.unit} ${spokenNorth}`);
    this.announcer.setLine('warning', warnKey, warnings);
  }

  /** The bubble of a level, while the phone is near flat: it floats to the high side. */
  private renderLevel(s: DrawState | null): void {
    const flat = s !== null && !this.stale && s.axis === 'screen-up' && s.tiltDeg < 20;
    this.el.level.setAttribute('visibility', flat ? 'visible' : 'hidden');
    if (!flat || !s) return;
    // Screen x/y from device x/y by the screen angle; the bubble goes up-slope, 12 units at 10° of tilt.
    const a = (s.screenAngleDeg * Math.PI) / 180,
      scale = 12 / Math.sin((10 * Math.PI) / 180);
    const x = s.upDeviceX * Math.cos(a) + s.upDeviceY * Math.sin(a),
      y = -s.upDeviceX * Math.sin(a) + s.upDeviceY * Math.cos(a);
    const r = Math.min(14, Math.hypot(x, y) * scale),
      ang = Math.atan2(y, x);
    this.el.bubble.setAttribute('cx', (r * Math.cos(ang)).toFixed(1));
    this.el.bubble.setAttribute('cy', (-r * Math.sin(ang)).toFixed(1));
    this.el.level.classList.toggle('level-ok', s.tiltDeg < 1);
  }

  /** A true (or magnetic) bearing as an angle on the dial: in the dial's north; null when it cannot be put there. */
  private onDial(b: LockedBearing): number | null {
    const s = this.last;
    if (!s || this.dialNorth === null) return null;
    const v = this.inView(b, s);
    return v.north === this.dialNorth ? v.deg : null;
  }

  /** Marks turn with the dial, each at its bearing in the dial's north. */
  private renderMarks(): void {
    const place = (mark: SVGElement, deg: number | null) => {
      const d = deg === null ? null : this.onDial({ deg, north: 'true' });
      mark.setAttribute('visibility', d === null ? 'hidden' : 'visible');
      if (d !== null) mark.setAttribute('transform', `rotate(${d.toFixed(2)})`);
    };
    place(this.el.destinationMark, this.marks.destinationDeg);
    place(this.el.sunMark, this.marks.sunDeg);
    place(this.el.moonMark, this.marks.moonDeg);
  }

  private renderBearing(s: DrawState, shown: LockedBearing | null): void {
    const el = this.el;
    const lock = this.locked;
    el.bearing.hidden = lock === null;
    const at = lock ? this.onDial(lock) : null;
    el.bearingMark.setAttribute('visibility', at === null ? 'hidden' : 'visible');
    if (!lock) {
      delete el.bearing.dataset.bearing;
      delete el.bearing.dataset.offBy;
      this.announcer.setLine('turn', '', '');
      return;
    }
    if (at !== null) el.bearingMark.setAttribute('transform', `rotate(${at.toFixed(2)})`);
    el.bearing.dataset.bearing = fmt(lock.deg);
    // A lock taken in one north, read in the other: convert through the declination.
    let now = shown;
    if (now && now.north !== lock.north && s.declinationDeg !== null) {
      now = { deg: now.deg + (lock.north === 'true' ? s.declinationDeg : -s.declinationDeg), north: lock.north };
    }
    const said = `Bearing ${this.formatted(lock)} · back ${this.formatted({ deg: backBearingDeg(lock.deg), north: lock.north })}`;
    if (!now || now.north !== lock.north) {
      el.bearing.dataset.offBy = '';
      el.bearing.textContent = said;
      this.announcer.setLine('turn', '', '');
      return;
    }
    const off = wrap180(lock.deg - now.deg);
    el.bearing.dataset.offBy = off.toFixed(2);
    const onCourse = Math.round(Math.abs(off)) === 0;
    const text = `${said} · ${onCourse ? 'on course' : `turn ${formatTurn(off, this.view.unit)} ${off > 0 ? 'right' : 'left'}`}`;
    el.bearing.textContent = text;
    this.announcer.setLine('turn', onCourse ? 'on course' : off > 0 ? 'right' : 'left', text);
  }

  /**
   * On an animation frame: turns the dial towards the target the short way. Returns whether it
   * has further to go (the page asks for another frame only then).
   */
  frame(dtMs: number): boolean {
    if (this.targetDeg === null) return false;
    if (this.drawnDeg === null || this.reducedMotion) {
      if (this.drawnDeg === this.targetDeg) return false;
      this.drawnDeg = this.targetDeg;
    } else {
      const d = wrap180(this.targetDeg - this.drawnDeg);
      if (d === 0) return false;
      // The last twentieth of a degree is under a device pixel at the rim of a phone's dial
      // (150 CSS px at 3 device px each: 0.13° a pixel): taken in one step rather than eased over frames.
      this.drawnDeg = Math.abs(d) < SNAP_DEG ? this.targetDeg : this.drawnDeg + d * Math.min(1, dtMs / EASE_MS);
    }
    this.turnDial(this.drawnDeg);
    return this.drawnDeg !== this.targetDeg;
  }

  /** The dial turns against the heading so that its N points at north; its letters and numbers turn back, to stay upright. */
  private turnDial(deg: number): void {
    this.dialTurn ??= rotation(this.el.dial);
    this.dialTurn.setRotate(-deg, 0, 0);
    for (const u of this.upright) u.turn.setRotate(deg, u.x, u.y);
  }
}

/** Why the field is distrusted, in words a user can act on. */
export function interferenceWhy(
  s: Pick<DrawState, 'disturbedReason' | 'fieldUt' | 'localFieldUt' | 'dipDeg' | 'localDipDeg' | 'expectedFieldUt' | 'source'>,
): string {
  const ref = Number.isFinite(s.localFieldUt) ? s.localFieldUt : s.expectedFieldUt;
  switch (s.disturbedReason) {
    case 'field-strength':
      if (ref === null || !(ref > 0)) return "the field is not as strong as the Earth's.";
      return `the field is ${Math.round(Math.abs(s.fieldUt / ref - 1) * 100)}% ${s.fieldUt > ref ? 'stronger' : 'weaker'} than ${Number.isFinite(s.localFieldUt) ? 'it has been here' : "the Earth's here"}.`;
    case 'dip':
      return Number.isFinite(s.localDipDeg)
        ? `the field dips ${Math.round(Math.abs(s.dipDeg - s.localDipDeg))}° ${s.dipDeg > s.localDipDeg ? 'more' : 'less'} than it has been here.`
        : "the field dips at an angle the Earth's does not have here.";
    case 'sudden-change':
      return 'the field just jumped, as when a magnet or a car goes by.';
    case 'heading-innovation':
      // On the default paths the field is not seen, only the phone's own compass.
      return s.source === 'magnetometer'
        ? 'the field turned while the gyroscope says the phone did not.'
        : "the phone's compass turned while the gyroscope says the phone did not; the gyroscope carries the heading.";
    default:
      return "the field is not the Earth's.";
  }
}
