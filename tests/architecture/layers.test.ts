/**
 * The layer rules of docs/layers.md, checked on every import of every file under src/, bench/,
 * scripts/ and bin/: which folder may import which, which packages each may use, that nothing
 * outside the core reaches past src/core/index.ts, that the page takes from the core only its named
 * face, and that no file imports itself round a cycle. Each failure names the file and the import.
 */
import { relative, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { type Import, importsOf, sourceFiles } from './imports';

const ROOT = fileURLToPath(new URL('../../', import.meta.url));

/** Roughly lowest first (MAY_IMPORT is the order). `wmm` (NOAA's coefficients) and `tests` are only ever imported here, never checked as importers. */
const LAYERS = [
  'core',
  'protocol',
  'nav',
  'sim',
  'eval',
  'node',
  'cli',
  'worker',
  'sensors',
  'ui',
  'page',
  'main',
  'bench',
  'scripts',
  'bin',
  'wmm',
  'tests',
] as const;
type Layer = (typeof LAYERS)[number];

/** The folders of src/ that are layers (src/main.ts and src/vite-env.d.ts are `main`). */
const SRC_LAYERS: readonly Layer[] = ['core', 'protocol', 'nav', 'sim', 'eval', 'node', 'cli', 'worker', 'sensors', 'ui', 'page'];
const TOP_LAYERS: readonly Layer[] = ['bench', 'scripts', 'bin', 'wmm', 'tests'];

/** The layer of a path relative to the root; null for a file in no layer (which is itself a failure). */
function layerOf(path: string): Layer | null {
  if (path === 'src/main.ts' || path === 'src/vite-env.d.ts') return 'main';
  const [top, folder, ...rest] = path.split('/') as [Layer, Layer, ...string[]];
  if (top === ('src' as string)) return rest.length > 0 && SRC_LAYERS.includes(folder) ? folder : null;
  return TOP_LAYERS.includes(top) ? top : null;
}

/** Which other layers each layer's files may import (a layer's files may always import each other). */
const MAY_IMPORT: Record<Layer, readonly Layer[]> = {
  core: [],
  protocol: ['core'],
  nav: ['core'],
  sim: ['core'],
  eval: ['core', 'sim'],
  node: ['core', 'sim', 'eval', 'wmm'],
  cli: ['core', 'sim', 'eval', 'node', 'wmm'],
  worker: ['core', 'protocol', 'wmm'],
  sensors: ['core', 'protocol'],
  ui: ['core', 'protocol', 'nav'],
  page: ['core', 'protocol', 'nav', 'sensors', 'ui'],
  main: ['core', 'protocol', 'nav', 'sensors', 'ui', 'page'],
  // The browser harness, until it moves to tests/helpers/.
  bench: ['core', 'protocol', 'nav', 'sim', 'eval', 'node', 'cli', 'worker', 'tests'],
  scripts: ['core', 'protocol', 'nav', 'sim', 'eval', 'node', 'cli', 'tests'],
  bin: [],
  wmm: [],
  tests: [],
};

/** Only these imports of a layer may carry code; the rest of what it may import it may take only types from. */
const TYPES_ONLY: Partial<Record<Layer, readonly Layer[]>> = {
  protocol: ['core'],
  sensors: ['core'],
};

/** Files loaded by URL rather than imported: the page starts the worker, which is a bundle of its own. */
const MAY_LOAD_BY_URL: Partial<Record<Layer, readonly Layer[]>> = { main: ['worker'] };

/**
 * The browser's main thread runs no engine: of the core's code it takes only these small pure
 * helpers (types it may take freely). The engine runs in the worker, reached through the protocol.
 */
const PAGE_FACE = new Set([
  'wrap180',
  'wrap360',
  'cardinal16',
  'calibrationFromJson',
  'calibrationToJson',
  'CalibrationFileError',
  'MAX_CALIBRATION_FILE_BYTES',
  'deviceOrientationQuaternion',
  'TRACE_STREAMS',
]);
const MAIN_THREAD: readonly Layer[] = ['protocol', 'nav', 'sensors', 'ui', 'page', 'main'];

/** The packages each layer may import ('node:*' is every Node built-in). */
const PACKAGES: Record<Layer, readonly string[]> = {
  core: ['gl-matrix', 'geomagnetism'],
  protocol: [],
  nav: ['geographiclib-geodesic', 'geodesy', 'astronomy-engine', 'lean-qr'],
  sim: [],
  eval: [],
  node: ['node:*'],
  cli: ['node:*'],
  worker: [],
  sensors: [],
  ui: [],
  page: ['idb-keyval'],
  main: ['virtual:pwa-register'],
  bench: ['node:*', 'vite', 'playwright-core'],
  scripts: ['node:*', 'vite', 'playwright-core'],
  bin: ['node:*', 'vite'],
  wmm: [],
  tests: [],
};

const CORE_DOOR = 'src/core/index.ts';
const CHECKED = ['src', 'bench', 'scripts', 'bin'];

const describeImport = (i: Import) => `${i.from}: '${i.specifier}'`;
const list = (ls: readonly string[]) => (ls.length ? ls.join(', ') : 'nothing');

/** Every way one import breaks the rules (none for a good one). */
function violations(i: Import): string[] {
  const from = layerOf(i.from);
  if (from === null) return []; // reported once, by the test that places every file
  if (i.packageName !== null) {
    return PACKAGES[from].includes(i.packageName) ? [] : [`${describeImport(i)}: ${from} may use the packages ${list(PACKAGES[from])}, not ${i.packageName}`];
  }
  if (i.target === null) return [`${describeImport(i)} resolves to no file`];
  const to = layerOf(i.target);
  if (to === null) return [`${describeImport(i)} reaches ${i.target}, which is in no layer`];
  const out: string[] = [];
  if (i.kind === 'url') {
    if (to !== from && !(MAY_LOAD_BY_URL[from] ?? []).includes(to) && !MAY_IMPORT[from].includes(to))
      out.push(`${describeImport(i)} (${from} → ${to}): ${from} may load by URL ${list(MAY_LOAD_BY_URL[from] ?? [])}, not ${to}`);
  } else if (to !== from && !MAY_IMPORT[from].includes(to)) {
    out.push(`${describeImport(i)} (${from} → ${to}): ${from} may import ${list(MAY_IMPORT[from])}, not ${to}`);
  }
  if (to !== from && (TYPES_ONLY[from] ?? []).includes(to) && !i.typeOnly)
    out.push(`${describeImport(i)} (${from} → ${to}): ${from} may take only types from ${to} (import type)`);
  if (to === 'core' && from !== 'core' && i.target !== CORE_DOOR)
    out.push(`${describeImport(i)} reaches past the core's door into ${i.target}: import it from src/core/index.ts`);
  if (to === 'core' && MAIN_THREAD.includes(from) && !i.typeOnly && i.kind !== 'url') {
    const code = i.valueNames.filter((n) => !PAGE_FACE.has(n));
    if (code.length > 0)
      out.push(`${describeImport(i)} takes ${code.join(', ')} from the core onto the main thread, outside its face (${[...PAGE_FACE].join(', ')})`);
  }
  return out;
}

const files = CHECKED.flatMap((d) => sourceFiles(`${ROOT}${d}`));
const imports = files.flatMap((f) => importsOf(f, ROOT));

describe('layers (docs/layers.md)', () => {
  it('reads the source tree', () => {
    // A guard against checks that pass because they read nothing: one import of each kind, as written in the source.
    expect(imports.some((i) => i.from === 'src/ui/settings.ts' && i.kind === 'static' && i.target === 'src/ui/dom.ts')).toBe(true);
    expect(imports.some((i) => i.from === 'src/main.ts' && i.kind === 'url' && i.target === 'src/worker/compass.worker.ts')).toBe(true);
    expect(imports.some((i) => i.from === 'src/page/controllers/navigation.ts' && i.kind === 'dynamic' && i.target === 'src/nav/lazy.ts')).toBe(true);
  });

  it('every file is in a layer', () => {
    const placed = files.map((f) => relative(ROOT, f).split(sep).join('/'));
    expect(
      placed.filter((p) => layerOf(p) === null).map((p) => `${p} is in no layer: place its folder in docs/layers.md and tests/architecture/layers.test.ts`),
    ).toEqual([]);
  });

  it('the rules themselves point only downwards: no two layers may import each other, round any loop', () => {
    const seen = new Set<Layer>();
    const path: Layer[] = [];
    const loops: string[] = [];
    const visit = (l: Layer) => {
      if (path.includes(l)) {
        loops.push([...path.slice(path.indexOf(l)), l].join(' → '));
        return;
      }
      if (seen.has(l)) return;
      seen.add(l);
      path.push(l);
      for (const next of [...MAY_IMPORT[l], ...(MAY_LOAD_BY_URL[l] ?? [])]) visit(next);
      path.pop();
    };
    LAYERS.forEach(visit);
    expect(loops).toEqual([]);
  });

  it("every import points down the layers, uses only its layer's packages, and enters the core by its door", () => {
    expect(imports.flatMap(violations)).toEqual([]);
  });

  // Of code, that is: a type-only import is erased by the compiler and runs nothing, so the parts
  // object's type may name the states of the modules that take it (as eslint's import/no-cycle
  // leaves type imports out too).
  it('no file imports itself round a cycle of code', () => {
    const next = new Map<string, string[]>();
    for (const i of imports) if (i.target !== null && i.kind !== 'url' && !i.typeOnly) next.set(i.from, [...(next.get(i.from) ?? []), i.target]);
    const done = new Set<string>();
    const stack: string[] = [];
    const cycles: string[] = [];
    const visit = (f: string) => {
      const at = stack.indexOf(f);
      if (at >= 0) {
        cycles.push([...stack.slice(at), f].join(' → '));
        return;
      }
      if (done.has(f)) return;
      stack.push(f);
      for (const t of next.get(f) ?? []) visit(t);
      stack.pop();
      done.add(f);
    };
    [...next.keys()].sort().forEach(visit);
    expect(cycles).toEqual([]);
  });

  it('src/core/index.ts exports by name, and only names something outside the core imports from it', () => {
    const door = importsOf(`${ROOT}${CORE_DOOR}`, ROOT);
    expect(door.filter((i) => i.exportedAs.includes('*')).map(describeImport)).toEqual([]);
    const exported = door.flatMap((i) => i.exportedAs);
    // Tests count as users: some import a part through the door, as the bench does.
    const outside = [...imports, ...sourceFiles(`${ROOT}tests`).flatMap((f) => importsOf(f, ROOT))].filter(
      (i) => i.target === CORE_DOOR && !i.from.startsWith('src/core/'),
    );
    const used = new Set(outside.flatMap((i) => i.names));
    expect(exported.filter((n) => !used.has(n))).toEqual([]);
  });
});
