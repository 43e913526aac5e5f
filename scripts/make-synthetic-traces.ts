/** Writes the synthetic traces to tests/traces/synthetic/ (see synthetic-traces.ts). */
import { mkdirSync, writeFileSync } from 'node:fs';
import { nodeMagneticModel } from '../src/node/node-model';
import { makeSyntheticTrace, syntheticSpecs } from '../src/sim/synthetic-traces';

const dir = new URL('../tests/traces/synthetic/', import.meta.url);
mkdirSync(dir, { recursive: true });
const model = nodeMagneticModel();
for (const spec of syntheticSpecs()) {
  const json = makeSyntheticTrace(spec, model.fieldAt);
  const text = JSON.stringify(json) + '\n';
  writeFileSync(new URL(`${spec.name}.trace.json`, dir), text);
  process.stderr.write(`${spec.name}.trace.json  ${(text.length / 1024).toFixed(0)} KiB\n`);
}
