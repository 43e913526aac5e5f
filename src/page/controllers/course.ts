/** The GNSS course: offered when moving fast, or shown instead of the compass in vehicle mode. */
import type { CourseMode, DrawState } from '../../protocol/messages';
import type { WorkerClient } from '../worker-client';

export interface CourseElements {
  box: HTMLElement;
  text: HTMLElement;
  toggle: HTMLButtonElement;
}

export class CourseController {
  private mode: CourseMode = 'offer';

  constructor(
    private readonly el: CourseElements,
    client: WorkerClient,
  ) {
    el.toggle.addEventListener('click', () => {
      this.mode = this.mode === 'vehicle' ? 'offer' : 'vehicle';
      client.send({ type: 'course-mode', mode: this.mode });
    });
  }

  show(st: DrawState): void {
    const shown = st.source === 'gnss' || st.gnssCourseDeg !== null;
    this.el.box.hidden = !shown;
    if (!shown) return;
    const kmh = st.gnssSpeedMps === null ? '' : `Moving at ${Math.round(st.gnssSpeedMps * 3.6)} km/h · `;
    const diff = st.courseDifferenceDeg === null ? '' : ` · the compass differs by ${Math.round(Math.abs(st.courseDifferenceDeg))}°`;
    this.el.text.textContent =
      st.source === 'gnss' ? `${kmh}showing the GNSS course (vehicle mode)` : `${kmh}GNSS course ${Math.round(st.gnssCourseDeg!) % 360}°${diff}`;
    this.el.box.dataset.difference = st.courseDifferenceDeg === null ? '' : st.courseDifferenceDeg.toFixed(1);
    this.el.toggle.textContent = this.mode === 'vehicle' ? 'Use the compass' : 'Use the GNSS course';
  }
}
