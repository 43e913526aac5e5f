/**
 * The status line: one message per topic, shown most important first, so that a later message
 * about storage never hides the one saying the sensors are refused. "settings" is what was found
 * wrong in the kept settings on load: said once, and not cleared by a later save going well.
 */
export const STATUS_TOPICS = ['sensor', 'position', 'calibration', 'storage', 'recording', 'settings', 'app'] as const;
export type StatusTopic = (typeof STATUS_TOPICS)[number];

export class StatusBoard {
  private readonly lines = new Map<StatusTopic, string>();
  constructor(private readonly el: HTMLElement) {}

  /** Sets the topic's message, or clears it with null. */
  say(topic: StatusTopic, text: string | null): void {
    if (text) this.lines.set(topic, text);
    else this.lines.delete(topic);
    this.el.textContent = STATUS_TOPICS.map((t) => this.lines.get(t))
      .filter(Boolean)
      .join(' ');
  }
}
