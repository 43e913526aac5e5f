/**
 * Every import of a source file, read with the bundler's own TypeScript parser (Vite's parseSync,
 * oxc), so what counts as an import is what the build and the type checker see: static imports
 * and re-exports, `import()`, `typeof import()` in types, and the worker started with
 * `new URL('…', import.meta.url)`. Comments and strings that merely look like imports are not.
 */
import { existsSync, readdirSync, readFileSync, statSync } from 'node:fs';
import { builtinModules } from 'node:module';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { parseSync, Visitor } from 'vite';

export interface Import {
  /** The importing file, relative to the repository root, with forward slashes. */
  from: string;
  /** As written in the source: './dom', 'node:fs', '../../wmm/WMM2025.COF?raw'. */
  specifier: string;
  /** A relative import's file (relative to the root, forward slashes); null for a package, or when it resolves to no file. */
  target: string | null;
  /** A package's name ('gl-matrix', '@scope/name', 'node:*' for every Node built-in); null for a relative import. */
  packageName: string | null;
  /** 'url' is a file named by new URL(…, import.meta.url): loaded, not imported (the page's worker). */
  kind: 'static' | 'dynamic' | 'url';
  /** Only types cross (import type, every specifier `type`, typeof import()): nothing of the target runs. */
  typeOnly: boolean;
  /** The names taken from the target; '*' for a namespace, a default, `export *` or import(). Empty for a side-effect import. */
  names: string[];
  /** Of `names`, those that carry code (not marked `type`). */
  valueNames: string[];
  /** For a re-export, the names it gives them (`export { a as b } from` gives b). */
  exportedAs: string[];
}

const NODE_BUILTINS = new Set(builtinModules);

/** Every .ts, .mts and .mjs file under `dir` (absolute), sorted, so reports come in a stable order. */
export function sourceFiles(dir: string): string[] {
  if (!existsSync(dir)) return [];
  const out: string[] = [];
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    if (e.isDirectory()) out.push(...sourceFiles(p));
    else if (/\.(ts|mts|mjs)$/.test(e.name)) out.push(p);
  }
  return out.sort();
}

const posix = (p: string) => p.split(sep).join('/');

/** The file a relative specifier names, the way the bundler's resolver finds it; null when none. */
function resolveRelative(fromAbs: string, specifier: string): string | null {
  const base = resolve(dirname(fromAbs), specifier.replace(/[?#].*$/, ''));
  const candidates = [base, `${base}.ts`, `${base}.d.ts`, `${base}.mjs`, join(base, 'index.ts'), base.replace(/\.js$/, '.ts')];
  return candidates.find((c) => existsSync(c) && statSync(c).isFile()) ?? null;
}

function packageOf(specifier: string): string {
  if (specifier.startsWith('node:') || NODE_BUILTINS.has(specifier.split('/')[0])) return 'node:*';
  const parts = specifier.split('/');
  return specifier.startsWith('@') ? parts.slice(0, 2).join('/') : parts[0];
}

interface Named {
  type: string;
  name?: string;
  value?: string;
}
const nameOf = (n: Named): string => n.name ?? n.value ?? '*';

/** The imports of one file (absolute path); `root` is the repository root the paths are relative to. */
export function importsOf(fileAbs: string, root: string): Import[] {
  const from = posix(relative(root, fileAbs));
  const { program, errors } = parseSync(fileAbs, readFileSync(fileAbs, 'utf8'));
  if (errors.length > 0) throw new Error(`${from} does not parse: ${errors[0].message}`);
  const out: Import[] = [];
  const add = (specifier: string, kind: Import['kind'], typeOnly: boolean, names: string[], valueNames: string[], exportedAs: string[] = []) => {
    const relativeSpec = specifier.startsWith('.');
    const targetAbs = relativeSpec ? resolveRelative(fileAbs, specifier) : null;
    out.push({
      from,
      specifier,
      kind,
      typeOnly,
      names,
      valueNames: typeOnly ? [] : valueNames,
      exportedAs,
      target: targetAbs === null ? null : posix(relative(root, targetAbs)),
      packageName: relativeSpec ? null : packageOf(specifier),
    });
  };
  // The nodes are typed loosely on purpose: only a handful of their fields are read.
  new Visitor({
    ImportDeclaration(n: any) {
      const specs: any[] = n.specifiers ?? [];
      const typeOnly = n.importKind === 'type' || (specs.length > 0 && specs.every((s) => s.importKind === 'type'));
      const named = (s: any) => (s.type === 'ImportSpecifier' ? nameOf(s.imported) : '*');
      add(n.source.value, 'static', typeOnly, specs.map(named), specs.filter((s) => s.importKind !== 'type').map(named));
    },
    ExportNamedDeclaration(n: any) {
      if (!n.source) return;
      const specs: any[] = n.specifiers ?? [];
      const typeOnly = n.exportKind === 'type' || (specs.length > 0 && specs.every((s) => s.exportKind === 'type'));
      add(
        n.source.value,
        'static',
        typeOnly,
        specs.map((s) => nameOf(s.local)),
        specs.filter((s) => s.exportKind !== 'type').map((s) => nameOf(s.local)),
        specs.map((s) => nameOf(s.exported)),
      );
    },
    ExportAllDeclaration(n: any) {
      add(n.source.value, 'static', n.exportKind === 'type', ['*'], ['*'], [n.exported ? nameOf(n.exported) : '*']);
    },
    ImportExpression(n: any) {
      // import(someVariable) names no file this check could follow.
      if (n.source.type === 'Literal' && typeof n.source.value === 'string') add(n.source.value, 'dynamic', false, ['*'], ['*']);
    },
    TSImportType(n: any) {
      const lit = n.argument?.type === 'TSLiteralType' ? n.argument.literal : (n.argument ?? n.source);
      if (lit && typeof lit.value === 'string') add(lit.value, 'static', true, ['*'], []);
    },
    NewExpression(n: any) {
      // new URL('./x', import.meta.url): a file the bundler emits and the code loads by URL.
      const [first, second] = n.arguments ?? [];
      const isUrl = n.callee.type === 'Identifier' && n.callee.name === 'URL';
      const isMetaUrl = second?.type === 'MemberExpression' && second.object?.type === 'MetaProperty' && second.property?.name === 'url';
      if (isUrl && isMetaUrl && first?.type === 'Literal' && typeof first.value === 'string' && resolveRelative(fileAbs, first.value) !== null) {
        add(first.value, 'url', false, ['*'], ['*']);
      }
    },
  }).visit(program);
  return out;
}
