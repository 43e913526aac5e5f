/** The position and declination dialog: parses what is typed, says what is wrong, hands on what is right. */
import { parseTypedNumber } from '../nav/typed';
import { byId } from '../page/dom';

/** A number typed by hand (see nav/typed.ts: every minus, a decimal comma, a trailing °). */
export const parseDegrees = parseTypedNumber;

export interface SettingsHandlers {
  setPosition(latDeg: number, lonDeg: number): void;
  setDeclination(declinationDeg: number | null): void;
  /** A line about the position in use, shown when the dialog opens. */
  describePosition(): string;
}

export function wireSettings(h: SettingsHandlers): void {
  const dialog = byId<HTMLDialogElement>('settings');
  const error = byId<HTMLElement>('settings-error');
  const lat = byId<HTMLInputElement>('lat'), lon = byId<HTMLInputElement>('lon'), decl = byId<HTMLInputElement>('declination');
  byId<HTMLButtonElement>('open-settings').addEventListener('click', () => {
    error.textContent = '';
    byId<HTMLElement>('position-now').textContent = h.describePosition();
    dialog.showModal();
  });
  byId<HTMLButtonElement>('save-position').addEventListener('click', () => {
    const la = parseDegrees(lat.value, -90, 90), lo = parseDegrees(lon.value, -180, 180);
    if (la === null || lo === null) {
      error.textContent = 'Enter the latitude as a number from −90 to 90 and the longitude from −180 to 180 (for example 60.17 and 24.94).';
      return;
    }
    h.setPosition(la, lo);
    dialog.close();
  });
  byId<HTMLButtonElement>('save-declination').addEventListener('click', () => {
    const d = parseDegrees(decl.value, -180, 180);
    if (d === null) {
      error.textContent = 'Enter the declination in degrees, east positive, west negative (for example 9.5 or −26).';
      return;
    }
    h.setDeclination(d);
    dialog.close();
  });
  byId<HTMLButtonElement>('auto-declination').addEventListener('click', () => {
    decl.value = '';
    h.setDeclination(null);
    dialog.close();
  });
}
