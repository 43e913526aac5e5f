/**
 * Keeps the screen on while the compass is visible (Screen Wake Lock). The browser drops the
 * lock whenever the page is hidden, so it is asked for again each time the page comes back.
 */
type Sentinel = EventTarget & { released: boolean; release(): Promise<void> };
type WakeLockApi = { request(type: 'screen'): Promise<Sentinel> };

export type WakeLockState = 'on' | 'off' | 'unsupported';

export function keepScreenOn(onChange: (state: WakeLockState) => void): void {
  const api = (navigator as Navigator & { wakeLock?: WakeLockApi }).wakeLock;
  if (!api) {
    onChange('unsupported');
    return;
  }
  let sentinel: Sentinel | null = null;
  const acquire = async () => {
    if (document.visibilityState !== 'visible' || (sentinel && !sentinel.released)) return;
    try {
      sentinel = await api.request('screen');
      onChange('on');
      sentinel.addEventListener('release', () => onChange('off'));
    } catch {
      // Refused (battery saver, no permission): the compass works, the screen may dim.
      onChange('off');
    }
  };
  document.addEventListener('visibilitychange', () => {
    void acquire();
  });
  void acquire();
}
