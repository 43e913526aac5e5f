/** Choosing among sources: the best one that works wins, lower ones are stopped, and failures say the most useful thing. */
import { describe, expect, it } from 'vitest';
import { chooseSource, mostActionable } from '../../src/sensors/choose-source';
import { type ReadingSink, type SourceHooks, SourceFailure, type SourceId } from '../../src/sensors/source';

function fake(id: SourceId, after: number, outcome: 'ok' | SourceFailure) {
  const log = { stopped: false };
  return {
    log,
    candidate: {
      id,
      start: (h: SourceHooks) =>
        new Promise<{ id: SourceId; stop(): void }>((resolve, reject) => {
          setTimeout(() => {
            if (outcome !== 'ok') {
              reject(outcome);
              return;
            }
            h.sink(1, after, id.length, 0, 0, 0); // the reading that proves it works
            resolve({
              id,
              stop: () => {
                log.stopped = true;
              },
            });
          }, after);
        }),
    },
  };
}

describe('chooseSource', () => {
  it('waits for the better source even when a worse one is ready first, and stops the worse one', async () => {
    const got: number[][] = [];
    const sink: ReadingSink = (...r) => {
      got.push(r);
    };
    const mag = fake('magnetometer', 30, 'ok');
    const aos = fake('absolute-orientation', 5, 'ok');
    const choice = await chooseSource([mag.candidate, aos.candidate], { sink, onFault() {} });
    expect(choice.source.id).toBe('magnetometer');
    await new Promise((r) => setTimeout(r, 10));
    expect(aos.log.stopped).toBe(true);
    // Only the winner's readings reached the engine.
    expect(got.map((r) => r[2])).toEqual(['magnetometer'.length]);
  });

  it('falls to the next source when the better one fails, and reports why it was passed over', async () => {
    const mag = fake('magnetometer', 5, new SourceFailure('unreadable', 'no magnetometer'));
    const aos = fake('absolute-orientation', 10, 'ok');
    const choice = await chooseSource([mag.candidate, aos.candidate], { sink() {}, onFault() {} });
    expect(choice.source.id).toBe('absolute-orientation');
    expect(choice.passedOver.map((f) => f.kind)).toEqual(['unreadable']);
  });

  it('when all fail: a refused permission or a policy is said; missing or broken sensors are "no compass sensor"', async () => {
    await expect(
      chooseSource(
        [
          fake('magnetometer', 1, new SourceFailure('unreadable', 'x')).candidate,
          fake('absolute-orientation', 1, new SourceFailure('denied', 'refused')).candidate,
        ],
        { sink() {}, onFault() {} },
      ),
    ).rejects.toThrow('refused');
    expect(mostActionable([new SourceFailure('unreadable', 'a'), new SourceFailure('no-readings', 'b')]).message).toMatch(/No compass sensor/);
    expect(mostActionable([new SourceFailure('policy', 'policy'), new SourceFailure('denied', 'denied')]).message).toBe('denied');
    expect(mostActionable([]).message).toMatch(/No compass sensor/);
  });
});
