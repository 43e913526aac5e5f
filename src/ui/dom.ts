// In ui/, the lowest browser layer, so the views (ui/settings.ts) and the page's controllers share
// these helpers without a view importing from page/.

/** The page's one way to find its elements (index.html holds every id the page uses). */
export const byId = <T extends Element>(id: string): T => document.getElementById(id) as unknown as T;

/** Hands a file to the browser's download (the URL is freed once the download has surely begun). */
export function saveFile(blob: Blob, name: string): void {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 30_000);
}

/** The screen's rotation from its natural orientation, a multiple of 90°. */
export function screenAngleDeg(): number {
  const a = screen.orientation?.angle ?? (window as { orientation?: number }).orientation ?? 0;
  return (((Math.round(a / 90) * 90) % 360) + 360) % 360;
}
