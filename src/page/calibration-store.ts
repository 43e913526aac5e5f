/**
 * The phone's calibration, kept in IndexedDB (via idb-keyval) with its date, quality and the
 * device it was made on, so the next start uses it at once. A stored record that is damaged,
 * or was made on another device (a restored backup, a synced profile), is ignored with a
 * message; a save that fails is reported and the calibration stays in use for this session.
 * Export and import use the same JSON, checked by the same reader as `compass replay --calibration`.
 */
import { del, get, set } from 'idb-keyval';
import { CalibrationFileError, MAX_CALIBRATION_FILE_BYTES, calibrationFromJson, calibrationToJson, type CalibrationJson, type MagCalibration } from '../core';

const KEY = 'calibration.v1';
/** A calibration file is a few hundred bytes; anything far larger is not one. */
export { MAX_CALIBRATION_FILE_BYTES };

export interface StoredCalibration extends CalibrationJson {
  format: 'compass-calibration';
  version: 1;
  savedAt: string;
  device: string;
}

/**
 * What identifies "this phone" as far as a web page can tell: the user agent with its version
 * numbers removed (they change with every browser update) and the screen's size. Two phones
 * of one model look alike; that is the price of not fingerprinting.
 */
export function deviceKey(): string {
  const ua = navigator.userAgent.replace(/[\d._]+/g, '#');
  return `${ua} | ${Math.min(screen.width, screen.height)}x${Math.max(screen.width, screen.height)}@${devicePixelRatio}`;
}

export function toStored(cal: MagCalibration, savedAt: Date = new Date()): StoredCalibration {
  return { format: 'compass-calibration', version: 1, ...calibrationToJson(cal), savedAt: savedAt.toISOString(), device: deviceKey() };
}

export type Loaded = { calibration: MagCalibration; savedAt: string; message: string } | { calibration: null; message: string | null };

/** Checks a stored or imported record; `where` names it in messages. */
export function readRecord(v: unknown, where: string, requireSameDevice: boolean): Loaded {
  const o = v as Partial<StoredCalibration> | null;
  if (typeof o !== 'object' || o === null || (o.format !== 'compass-calibration' && o.solver === undefined)) {
    return { calibration: null, message: `${where} is not a compass calibration; it was ignored.` };
  }
  let cal: MagCalibration;
  try {
    cal = calibrationFromJson(o, where);
  } catch (e) {
    if (e instanceof CalibrationFileError) return { calibration: null, message: `${e.message}. It was ignored.` };
    throw e;
  }
  // A record that does not name its device (an older or hand-made one) may come from any
  // phone: it is treated as from an unknown device, never let through unchecked.
  if (requireSameDevice && typeof o.device !== 'string') {
    return {
      calibration: null,
      message: `${where} does not say which device it was made on, so it may be another phone's; it was ignored and the compass calibrates afresh.`,
    };
  }
  if (requireSameDevice && o.device !== deviceKey()) {
    return { calibration: null, message: `${where} was made on another device; it was ignored and the compass calibrates afresh.` };
  }
  const when = typeof o.savedAt === 'string' && Number.isFinite(Date.parse(o.savedAt)) ? o.savedAt.slice(0, 10) : 'an unknown date';
  return { calibration: cal, savedAt: when, message: `Using the calibration from ${when} (${cal.quality}).` };
}

export async function loadCalibration(): Promise<Loaded> {
  let v: unknown;
  try {
    v = await get(KEY);
  } catch {
    return { calibration: null, message: 'The stored calibration could not be read (storage is blocked); the compass calibrates afresh.' };
  }
  if (v === undefined) return { calibration: null, message: null };
  const r = readRecord(v, 'The stored calibration', true);
  if (!r.calibration) await del(KEY).catch(() => {});
  return r;
}

/** Returns null on success, or what went wrong. */
export async function saveCalibration(cal: MagCalibration): Promise<string | null> {
  try {
    await set(KEY, toStored(cal));
    return null;
  } catch {
    return 'The calibration could not be saved on this phone (storage full or blocked); it is used until you close the app.';
  }
}

/** Returns null once the stored calibration is gone, or what went wrong. */
export async function forgetCalibration(): Promise<string | null> {
  try {
    await del(KEY);
    return null;
  } catch {
    return 'The calibration is reset for now, but it could not be removed from storage; it may come back on the next start.';
  }
}

/** Parses an imported file's text, refusing oversized or hostile input quickly. */
export function parseImport(text: string, name: string): Loaded {
  if (text.length > MAX_CALIBRATION_FILE_BYTES) return { calibration: null, message: `${name} is too large to be a calibration (${text.length} bytes).` };
  let v: unknown;
  try {
    v = JSON.parse(text);
  } catch {
    return { calibration: null, message: `${name} is not valid JSON.` };
  }
  const r = readRecord(v, name, false);
  return r.calibration ? { ...r, message: `Imported the calibration from ${name} (${r.calibration.quality}).` } : r;
}
