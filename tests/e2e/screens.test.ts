/**
 * The main screen as a user meets it (issue #21), in the built app in headless Chromium with
 * virtual sensors, at Helsinki heading for Stockholm with the longest content (a named
 * destination, a followed bearing, mils, grid north, an interference warning):
 * - it never scrolls at 360×640, 390×844 or 844×390, and its buttons are on screen;
 * - in every north and unit, the ring's value under the pointer (read from where the browser drew
 *   its numbers) is the digits', and each mark sits at the ring value its line names;
 * - the live region says what is drawn, each time it speaks;
 * - axe finds no violation of any impact on any screen.
 */
import { createRequire } from 'node:module';
import { readFileSync } from 'node:fs';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { feedFor, feedUntil, haveChrome } from '../helpers/browser-harness';
import { launchOnApp } from '../helpers/e2e-app';
import { ANGLE_UNITS, type AngleUnit, type NorthReference } from '../../src/nav/units';
import { VIEWPORTS, flat, longestScreen, newPhone, onDesk } from './screens-setup';

const AXE = readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

/**
 * What the dial shows, read from the drawing: for each number on the ring, where the browser put
 * it (its anchor through the element's own transforms, getCTM) as an angle from the pointer
 * (straight up), gives the ring value under the pointer; likewise for the marks.
 */
const READ_DIAL = `(() => {
  const svg = document.getElementById('rose');
  const at = (el, x, y) => { const p = svg.createSVGPoint(); p.x = x; p.y = y; return p.matrixTransform(el.getCTM()); };
  // The rose's centre, where the dial turns about.
  const c = at(document.getElementById('dial'), 0, 0);
  const angleOf = (el, x, y) => {
    const q = at(el, x, y);
    return ((Math.atan2(q.x - c.x, -(q.y - c.y)) * 180) / Math.PI + 360) % 360;
  };
  const labels = [...document.querySelectorAll('#labels text')].map((t) => ({
    value: Number(t.textContent), screenDeg: angleOf(t, Number(t.getAttribute('x')), Number(t.getAttribute('y'))),
  }));
  const mark = (id, y) => { const m = document.getElementById(id); return m.getAttribute('visibility') === 'visible' ? angleOf(m, 0, y) : null; };
  const text = (id) => document.getElementById(id).textContent;
  return {
    labels, digits: text('heading-digits'), north: text('heading-north'), cardinal: text('heading-cardinal'),
    spoken: text('spoken'), bearing: text('bearing'), transform: document.getElementById('dial').getAttribute('transform'), shown: document.getElementById('heading').dataset.shown, destination: text('destination'),
    bearingMark: mark('bearing-mark', -86), destinationMark: mark('destination-mark', -86),
  };
})()`;
interface Dial {
  labels: Array<{ value: number; screenDeg: number }>;
  digits: string;
  north: string;
  cardinal: string;
  spoken: string;
  bearing: string;
  destination: string;
  bearingMark: number | null;
  destinationMark: number | null;
}

const mod = (x: number, m: number) => ((x % m) + m) % m;
/** The ring value at a screen angle (clockwise from the pointer), from every number on the ring; they must agree. */
function ringValueAt(d: Dial, screenDeg: number, turn: number): number {
  const values = d.labels.map((l) => mod(l.value + ((screenDeg - l.screenDeg) * turn) / 360, turn));
  const sx = values.reduce((a, v) => a + Math.sin((v / turn) * 2 * Math.PI), 0),
    sy = values.reduce((a, v) => a + Math.cos((v / turn) * 2 * Math.PI), 0);
  const mean = mod((Math.atan2(sx, sy) / (2 * Math.PI)) * turn, turn);
  for (const v of values)
    expect(Math.abs(mod(v - mean + turn / 2, turn) - turn / 2), `every ring number agrees: ${JSON.stringify(d.labels)} at ${screenDeg}`).toBeLessThan(
      turn * 1e-4,
    );
  return mean;
}
const unitDiff = (a: number, b: number, turn: number) => Math.abs(mod(a - b + turn / 2, turn) - turn / 2);

describe.skipIf(!haveChrome)('the main screen in Chromium', () => {
  let browser: Browser;
  let url: string;

  beforeAll(async () => {
    ({ browser, url } = await launchOnApp());
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
  });

  it("never scrolls at 360×640, 390×844 or 844×390 with the longest content; the buttons and the screens' bar are fully on screen; the header is one line", async () => {
    const { context, page, cdp } = await newPhone(browser, VIEWPORTS.portrait);
    await longestScreen(page, cdp, url);
    // Recording too: the Stop button carries its time and size.
    await page.click('#record');
    await page.click('#record-go');
    await expect.poll(() => page.textContent('#record')).toMatch(/Stop · 0:0\d · \d\.\d\d MB/);
    for (const [name, viewport] of Object.entries(VIEWPORTS)) {
      await page.setViewportSize(viewport);
      await feedFor(page, cdp, onDesk(200), 600);
      const m = await page.evaluate(() => {
        const rect = (sel: string) => {
          const r = document.querySelector(sel)!.getBoundingClientRect();
          return { top: r.top, bottom: r.bottom, left: r.left, right: r.right, height: r.height, width: r.width };
        };
        const shown = (id: string) => getComputedStyle(document.getElementById(id)!).display !== 'none';
        return {
          scrollH: document.documentElement.scrollHeight,
          scrollW: document.documentElement.scrollWidth,
          innerH: innerHeight,
          innerW: innerWidth,
          buttons: ['#lock', '#record', '#open-navigate', '#open-follow', '#open-calibration', '#open-diagnostics', '#open-settings', '#open-browser-info'].map(
            (s) => {
              const el = document.querySelector(s)!;
              // Its words fit inside it (none cut off at its edge).
              return { s, ...rect(s), clipped: el.scrollWidth > el.clientWidth + 1 || el.scrollHeight > el.clientHeight + 1 };
            },
          ),
          header: rect('#header-status'),
          headerLine: parseFloat(getComputedStyle(document.getElementById('header-status')!).lineHeight) || 20,
          rose: rect('#rose'),
          readout: rect('.readout'),
          actions: rect('.actions'),
          warnings: document.getElementById('warnings')!.textContent,
          lockText: document.getElementById('lock')!.textContent,
          guidance: ['bearing', 'destination', 'link-refused'].filter(shown),
          digits: document.getElementById('heading-digits')!.textContent,
        };
      });
      const at = `${name} ${viewport.width}×${viewport.height}`;
      // The interference warning (held, or the heading withheld: without a gyroscope it may come to either).
      expect(m.warnings, at).toMatch(/^(Magnetic interference|No heading): the field is \d+% stronger/);
      expect(m.lockText, at).toBe('Release bearing');
      expect(m.scrollH, `${at}: the document's height`).toBeLessThanOrEqual(m.innerH);
      expect(m.scrollW, `${at}: the document's width`).toBeLessThanOrEqual(m.innerW);
      for (const b of m.buttons) {
        expect(b.top, `${at} ${b.s}`).toBeGreaterThanOrEqual(0);
        expect(b.left, `${at} ${b.s}`).toBeGreaterThanOrEqual(0);
        expect(b.bottom, `${at} ${b.s}`).toBeLessThanOrEqual(m.innerH);
        expect(b.right, `${at} ${b.s}`).toBeLessThanOrEqual(m.innerW);
        expect(b.height, `${at} ${b.s} is a finger's size`).toBeGreaterThanOrEqual(44);
        expect(b.clipped, `${at} ${b.s}'s words fit in it`).toBe(false);
      }
      // The reading is not under the buttons, and the rose is not under the reading.
      expect(m.readout.bottom, at).toBeLessThanOrEqual(m.actions.top + 0.5);
      if (name === 'landscape') expect(m.rose.right, at).toBeLessThanOrEqual(m.readout.left + 0.5);
      else expect(m.rose.bottom, at).toBeLessThanOrEqual(m.readout.top + 0.5);
      expect(Math.min(m.rose.width, m.rose.height), `${at}: the rose keeps a readable size`).toBeGreaterThanOrEqual(180);
      // One line in the header; one guidance line (the followed bearing, with a destination set too).
      expect(m.header.height, at).toBeLessThanOrEqual(m.headerLine * 1.5);
      expect(m.guidance, at).toEqual(['bearing']);
    }
    await context.close();
  }, 90_000);

  it('in every north and every unit, the ring value under the pointer is the digits, the marks sit at the values their lines name, and the live region says what is drawn', async () => {
    const { context, page, cdp } = await newPhone(browser, VIEWPORTS.portrait);
    // Every announcement, with what the screen drew at that moment.
    await page.addInitScript(() => {
      const w = window as unknown as { said: Array<{ spoken: string; digits: string; north: string; cardinal: string }> };
      w.said = [];
      document.addEventListener('DOMContentLoaded', () => {
        const text = (id: string) => document.getElementById(id)!.textContent ?? '';
        new MutationObserver(() =>
          w.said.push({ spoken: text('spoken'), digits: text('heading-digits'), north: text('heading-north'), cardinal: text('heading-cardinal') }),
        ).observe(document.getElementById('spoken')!, { childList: true, characterData: true, subtree: true });
      });
    });
    await longestScreen(page, cdp, url, 200);
    await feedUntil(page, cdp, flat(200), (x) => !/interference/i.test(x.warnings) && x.digits !== '---', 20_000);
    const units = Object.keys(ANGLE_UNITS) as AngleUnit[];
    const spokenUnit: Record<AngleUnit, string> = { deg: 'degrees', 'mil-nato': 'mils', 'mil-6000': 'mils', 'mil-6300': 'streck', grad: 'gon' };
    const northWord: Record<string, string> = { T: 'true north', M: 'magnetic north', G: 'grid north' };
    for (const north of ['true', 'magnetic', 'grid'] as NorthReference[]) {
      for (const unit of units) {
        const turn = ANGLE_UNITS[unit].perTurn;
        // The digits are rounded to the unit; the drawing turns to 0.01° (its transforms' precision).
        const tol = 0.5 + (0.005 * turn) / 360 + 1e-6;
        await page.click('#open-settings');
        await page.selectOption('#north', north);
        await page.selectOption('#unit', unit);
        await page.keyboard.press('Escape');
        await feedFor(page, cdp, flat(200), 500);
        // Readings paused (the sensor's silence is only called after 2.5 s): the drawing is of the last state.
        await page.waitForTimeout(400);
        const d = (await page.evaluate(READ_DIAL)) as Dial;
        const at = `${north} north, ${unit}`;
        expect(d.north, at).toBe({ true: 'T', magnetic: 'M', grid: 'G' }[north]);
        const digits = Number(/^(\d+)/.exec(d.digits)![1]);
        expect(d.digits, at).toMatch(new RegExp(`^\\d+${ANGLE_UNITS[unit].label}$`));
        // The ring's numbers are round in the unit.
        expect(
          d.labels.every((l) => l.value % (unit === 'deg' ? 30 : unit === 'grad' ? 50 : 500) === 0),
          `${at}: ${d.labels.map((l) => l.value)}`,
        ).toBe(true);
        expect(
          unitDiff(ringValueAt(d, 0, turn), digits, turn),
          `${at}: the ring under the pointer against the digits ${d.digits} (${JSON.stringify(d)})`,
        ).toBeLessThanOrEqual(tol);
        // The bearing mark at the ring value the bearing line names, likewise the destination's.
        const named = (line: string, re: RegExp) => Number(re.exec(line)![1]);
        const bearing = named(d.bearing, /^Bearing (\d+)/);
        expect(d.bearing, at).toMatch(new RegExp(`^Bearing \\d+${ANGLE_UNITS[unit].label} ${d.north} `));
        expect(unitDiff(ringValueAt(d, d.bearingMark!, turn), bearing, turn), `${at}: the bearing mark against "${d.bearing}"`).toBeLessThanOrEqual(tol);
        const dest = named(d.destination, / at (\d+)/);
        expect(unitDiff(ringValueAt(d, d.destinationMark!, turn), dest, turn), `${at}: the destination mark against "${d.destination}"`).toBeLessThanOrEqual(
          tol,
        );
        // Said as drawn: the value, the unit, the cardinal point and the north.
        // (Fed meanwhile: the region speaks at most every 3 s, and a silent sensor blanks the heading.)
        const spokenAsDrawn = (x: Dial) =>
          new RegExp(`^${/^(\d+)/.exec(x.digits)?.[1]} ${spokenUnit[unit]}, ${x.cardinal}, ${northWord[x.north]}`).test(x.spoken);
        let now = d;
        for (const until = Date.now() + 5000; !spokenAsDrawn(now) && Date.now() < until; ) {
          await feedFor(page, cdp, flat(200), 200);
          now = (await page.evaluate(READ_DIAL)) as Dial;
        }
        expect(now.spoken, `${at}: said as drawn, ${now.digits} ${now.north} ${now.cardinal}`).toMatch(
          new RegExp(`^${/^(\d+)/.exec(now.digits)?.[1]} ${spokenUnit[unit]}, ${now.cardinal}, ${northWord[now.north]}`),
        );
      }
    }
    // Each time the region spoke, it said what the screen showed then; never "No heading" over a drawn heading.
    const said = await page.evaluate(() => (window as unknown as { said: Array<{ spoken: string; digits: string; north: string; cardinal: string }> }).said);
    expect(said.length).toBeGreaterThan(10);
    for (const s of said) {
      if (s.digits === '---') {
        expect(s.spoken).toMatch(/^No heading/);
        continue;
      }
      const [, value, label] = /^(\d+)(.*)$/.exec(s.digits)!;
      const word = ({ '°': 'degrees', ' mil': 'mils', ' str': 'streck', ' gon': 'gon' } as Record<string, string>)[label];
      expect(s.spoken, JSON.stringify(s)).toMatch(new RegExp(`^${value} ${word}, ${s.cardinal}, ${northWord[s.north]}`));
    }
    await context.close();
  }, 180_000);

  it('the turn is announced when it changes (left, right, on course), not on every reading', async () => {
    const { context, page, cdp } = await newPhone(browser, VIEWPORTS.portrait);
    await page.goto(url);
    await feedUntil(page, cdp, flat(100), (x) => x.trueHeading !== '');
    await feedFor(page, cdp, flat(100), 300);
    await page.click('#lock');
    expect(await page.getAttribute('#lock', 'aria-pressed')).toBe('true');
    await page.evaluate(() => {
      const w = window as unknown as { said: string[] };
      w.said = [];
      new MutationObserver(() => w.said.push(document.getElementById('spoken')!.textContent ?? '')).observe(document.getElementById('spoken')!, {
        childList: true,
        characterData: true,
        subtree: true,
      });
    });
    // Turn left of the bearing: the bearing is to the right, said once with the line.
    await feedFor(page, cdp, flat(70), 1500);
    const bearing = await page.textContent('#bearing');
    expect(bearing).toMatch(/turn 30° right$/);
    await feedFor(page, cdp, flat(72), 1500);
    const said = await page.evaluate(() => (window as unknown as { said: string[] }).said);
    const turns = said.filter((t) => / · Bearing .* turn \d+° right$/.test(t));
    expect(turns.length, said.join('\n')).toBe(1);
    await context.close();
  }, 60_000);

  it('axe finds no violation of any impact on any screen', async () => {
    const { context, page, cdp } = await newPhone(browser, VIEWPORTS.portrait);
    await longestScreen(page, cdp, url);
    const check = async (screen: string) => {
      await page.evaluate(AXE);
      const v = await page.evaluate(async () => {
        const r = await (
          window as unknown as {
            axe: { run(ctx: Document, o: object): Promise<{ violations: Array<{ id: string; impact: string; nodes: Array<{ target: string[] }> }> }> };
          }
        ).axe.run(document, { resultTypes: ['violations'] });
        return r.violations.map((x) => `${x.impact} ${x.id}: ${x.nodes.map((n) => n.target.join(' ')).join(', ')}`);
      });
      expect(v, screen).toEqual([]);
    };
    await check('main');
    for (const [button, dialog] of [
      ['#open-navigate', 'navigate'],
      ['#open-follow', 'follow-dialog'],
      ['#open-settings', 'settings'],
      ['#open-calibration', 'calibration'],
      ['#open-diagnostics', 'diagnostics'],
      ['#open-browser-info', 'browser-info'],
    ] as const) {
      await page.click(button);
      await feedFor(page, cdp, onDesk(200), 300);
      await check(dialog);
      await page.keyboard.press('Escape');
    }
    await page.click('#open-navigate');
    await page.click('#open-sun-check');
    await check('sun-check');
    await page.keyboard.press('Escape');
    await page.click('#record');
    await check('record-start');
    await page.click('#record-go');
    await feedFor(page, cdp, onDesk(200), 1200);
    await check('recording');
    await page.click('#record');
    await page.waitForSelector('#record-done[open]');
    await check('record-done');
    await context.close();
  }, 120_000);
});
