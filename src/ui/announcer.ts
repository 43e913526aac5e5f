/**
 * The one live region of the main screen: what is drawn (value, unit, north, cardinal), at a calm
 * rate, and the lines that call for action (the turn, arrival, interference) said once, when they
 * change, not on every reading. DOM only.
 */

/** The reading is said at most this often while it changes. */
export const READING_EVERY_MS = 3000;
export const NO_HEADING = 'No heading';

export class Announcer {
  private lastReadingMs = -Infinity;
  /** Until the first state, there is no heading: a line said before it is said after these words. */
  private reading = NO_HEADING;
  /** The unit and north of the last reading told. */
  private terms = '';
  private said = '';
  private readonly topics = new Map<string, string>();
  private event: string | null = null;
  private trailing: ReturnType<typeof setTimeout> | 0 = 0;

  constructor(private readonly region: HTMLElement) {}

  /**
   * What the screen shows now. Said when it changes, but not sooner than READING_EVERY_MS after
   * the last; at once when a heading appears or goes ("No heading" must never linger over a
   * drawn heading, nor a heading over none), and at once when `terms` (the unit and north it is
   * said in) changed: a user who has just chosen mils must not hear degrees for three seconds.
   */
  setReading(text: string, hasHeading: boolean, nowMs: number, terms = ''): void {
    const had = this.reading !== NO_HEADING;
    this.reading = text;
    const newTerms = terms !== this.terms;
    this.terms = terms;
    if (text === this.currentReading()) return;
    const urgent = had !== hasHeading || (newTerms && hasHeading);
    const waitMs = READING_EVERY_MS - (nowMs - this.lastReadingMs);
    if (!urgent && waitMs > 0) {
      // Said once the calm interval is over, so a heading that settles is said as it is drawn.
      this.trailing ||= setTimeout(() => {
        this.trailing = 0;
        this.sayReading(performance.now());
      }, waitMs);
      return;
    }
    this.sayReading(nowMs);
  }

  private sayReading(nowMs: number): void {
    if (this.reading === this.currentReading()) return;
    this.lastReadingMs = nowMs;
    this.event = null;
    this.write();
  }

  /**
   * A line that calls for action, under a topic ("turn", "warning"): said, with the reading,
   * when its `key` (its kind: "left", "right", "arrived"…) changes; "" for none.
   */
  setLine(topic: string, key: string, text: string): void {
    if ((this.topics.get(topic) ?? '') === key) return;
    this.topics.set(topic, key);
    if (key === '') return;
    this.event = text;
    this.write();
  }

  private currentReading(): string {
    return this.said.split(' · ')[0];
  }

  private write(): void {
    const text = this.event ? `${this.reading} · ${this.event}` : this.reading;
    if (text === this.said) return;
    this.said = text;
    this.region.textContent = text;
  }
}
