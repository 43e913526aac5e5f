/**
 * "What this browser gives": the sources found and the one running, each stream's measured rate,
 * the permissions, whether the raw Magnetometer is exposed (a Chrome flag), and what that means
 * for accuracy, as one copyable text: the first thing to paste into a bug report, beside a trace.
 */
import { ReadingKind } from '../../protocol/messages';
import { byId } from '../../ui/dom';
import type { ReadingBatcher } from '../reading-batcher';
import { SOURCE_NAMES, type SensorSupervisor } from '../sensor-supervisor';

/** Rates are counted over this window. */
const RATE_WINDOW_MS = 5000;
const STREAMS: Array<[ReadingKind, string]> = [
  [ReadingKind.Magnetometer, 'magnetometer'],
  [ReadingKind.Accelerometer, 'accelerometer'],
  [ReadingKind.Gyroscope, 'gyroscope'],
  [ReadingKind.AbsoluteOrientation, 'AbsoluteOrientationSensor'],
  [ReadingKind.DeviceOrientationAbsolute, 'deviceorientationabsolute'],
  [ReadingKind.WebkitCompass, 'iOS compass heading'],
  [ReadingKind.Course, 'GNSS fixes'],
];

export class BrowserInfo {
  private readonly times = new Map<ReadingKind, number[]>();
  private readonly dialog = byId<HTMLDialogElement>('browser-info');
  private readonly text = byId<HTMLElement>('browser-info-text');

  constructor(
    private readonly sensors: SensorSupervisor,
    readings: ReadingBatcher,
  ) {
    readings.listen((kind) => {
      let t = this.times.get(kind);
      if (!t) this.times.set(kind, (t = []));
      const now = performance.now();
      t.push(now);
      while (t[0] < now - RATE_WINDOW_MS) t.shift();
    });
    byId<HTMLButtonElement>('open-browser-info').addEventListener('click', () => {
      void this.render();
      this.dialog.showModal();
    });
    byId<HTMLButtonElement>('copy-browser-info').addEventListener('click', async () => {
      const err = byId<HTMLElement>('browser-info-error');
      try {
        await navigator.clipboard.writeText(this.text.textContent ?? '');
        err.textContent = 'Copied.';
      } catch {
        err.textContent = 'Copying is not allowed here: select the text and copy it.';
      }
    });
  }

  private rate(kind: ReadingKind): number {
    const now = performance.now();
    const t = (this.times.get(kind) ?? []).filter((x) => x >= now - RATE_WINDOW_MS);
    if (t.length < 2) return 0;
    return (t.length - 1) / ((t[t.length - 1] - t[0]) / 1000);
  }

  async render(): Promise<void> {
    const lines: string[] = [];
    const running = this.sensors.running;
    const w = window as unknown as Record<string, unknown>;
    lines.push(`Running: ${running ? SOURCE_NAMES[running.id] : 'no compass source'}`);
    lines.push(`Sources found: ${this.sensors.candidates.length ? this.sensors.candidates.map((c) => SOURCE_NAMES[c]).join(', ') : 'none'}`);
    lines.push('Rates over the last 5 s:');
    const rates = STREAMS.map(([kind, name]) => [name, this.rate(kind)] as const).filter(([, r]) => r > 0);
    for (const [name, r] of rates) lines.push(`  ${name}: ${r.toFixed(1)} Hz`);
    if (rates.length === 0) lines.push('  none');
    lines.push(
      `APIs: ${['Magnetometer', 'Accelerometer', 'Gyroscope', 'AbsoluteOrientationSensor'].map((k) => `${k} ${k in w ? 'yes' : 'no'}`).join(', ')}; deviceorientationabsolute ${'ondeviceorientationabsolute' in w ? 'yes' : 'no'}; iOS compass ${'DeviceOrientationEvent' in w && 'webkitCompassHeading' in DeviceOrientationEvent.prototype ? 'yes' : 'no'}`,
    );
    const perms: string[] = [];
    for (const name of ['magnetometer', 'accelerometer', 'gyroscope', 'geolocation']) {
      try {
        perms.push(`${name} ${(await navigator.permissions.query({ name: name as PermissionName })).state}`);
      } catch {
        perms.push(`${name} unknown`);
      }
    }
    lines.push(`Permissions: ${perms.join(', ')}`);
    lines.push(`Secure context: ${isSecureContext ? 'yes' : 'no'}`);
    const flag = 'Magnetometer' in w;
    lines.push(
      flag
        ? 'Raw magnetometer: exposed. The app calibrates the field itself, sees interference, and states a measured ±.'
        : "Raw magnetometer: not exposed (in Chrome, chrome://flags/#enable-generic-sensor-extra-classes turns it on). The app uses the phone's own compass, checked against the gyroscope when there is one; it cannot see the field, so interference shows only as a turn the gyroscope does not make.",
    );
    lines.push(`Browser: ${navigator.userAgent}`);
    this.text.textContent = lines.join('\n');
  }
}
