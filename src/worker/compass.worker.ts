/** Glue: messages in, `handle`, messages out. All logic is in handle.ts. */
import type { ToWorker } from '../protocol/messages';
import { createWorkerState, events, handle } from './handle';
import { magneticModel } from './magnetic-model';

const ws = createWorkerState(magneticModel);
const scope = self as unknown as { onmessage: ((ev: MessageEvent<ToWorker>) => void) | null; postMessage(m: unknown): void };

scope.onmessage = (ev) => {
  const reply = handle(ws, ev.data);
  if (reply) scope.postMessage(reply);
  for (const e of events(ws)) scope.postMessage(e);
};
