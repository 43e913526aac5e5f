/**
 * The position and declination forms of the settings: each a form, so Enter (the keyboard's Go)
 * does its main action; what is wrong is said beside its field; what is right is handed on.
 */
import { parseTypedNumber } from '../nav/typed';
import { byId } from './dom';
import { setFieldError } from './field-error';

/** A number typed by hand (see nav/typed.ts: every minus, a decimal comma, a trailing °). */
export const parseDegrees = parseTypedNumber;

export interface SettingsHandlers {
  setPosition(latDeg: number, lonDeg: number): void;
  /** Back to location services after a position typed by hand. */
  useLocation(): void;
  setDeclination(declinationDeg: number | null): void;
  /** A line about the position in use, shown when the dialog opens; and whether it was typed by hand. */
  describePosition(): { text: string; manual: boolean };
}

export function wireSettings(h: SettingsHandlers): void {
  const dialog = byId<HTMLDialogElement>('settings');
  const lat = byId<HTMLInputElement>('lat'),
    lon = byId<HTMLInputElement>('lon'),
    decl = byId<HTMLInputElement>('declination');
  const latError = byId<HTMLElement>('lat-error'),
    lonError = byId<HTMLElement>('lon-error'),
    declError = byId<HTMLElement>('declination-error');
  const useLocation = byId<HTMLButtonElement>('use-location');
  const describe = () => {
    const d = h.describePosition();
    byId<HTMLElement>('position-now').textContent = d.text;
    useLocation.hidden = !d.manual;
  };
  const clear = () => {
    setFieldError(lat, latError, null);
    setFieldError(lon, lonError, null);
    setFieldError(decl, declError, null);
  };
  byId<HTMLButtonElement>('open-settings').addEventListener('click', () => {
    clear();
    describe();
    dialog.showModal();
  });
  for (const [f, e] of [
    [lat, latError],
    [lon, lonError],
    [decl, declError],
  ] as const)
    f.addEventListener('input', () => setFieldError(f, e, null));
  byId<HTMLFormElement>('position-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const la = parseDegrees(lat.value, -90, 90),
      lo = parseDegrees(lon.value, -180, 180);
    setFieldError(lat, latError, la === null ? 'Enter the latitude as a number from −90 to 90 (for example 60.17, or −33.92 for the south).' : null);
    setFieldError(lon, lonError, lo === null ? 'Enter the longitude as a number from −180 to 180 (for example 24.94, or −70.6 for the west).' : null);
    if (la === null) {
      lat.focus();
      return;
    }
    if (lo === null) {
      lon.focus();
      return;
    }
    h.setPosition(la, lo);
    dialog.close();
  });
  useLocation.addEventListener('click', () => {
    h.useLocation();
    describe();
  });
  byId<HTMLFormElement>('declination-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const d = parseDegrees(decl.value, -180, 180);
    if (d === null) {
      setFieldError(decl, declError, 'Enter the declination in degrees, east positive, west negative (for example 9.5 or −26).');
      decl.focus();
      return;
    }
    setFieldError(decl, declError, null);
    h.setDeclination(d);
    dialog.close();
  });
  byId<HTMLButtonElement>('auto-declination').addEventListener('click', () => {
    decl.value = '';
    h.setDeclination(null);
    dialog.close();
  });
}
