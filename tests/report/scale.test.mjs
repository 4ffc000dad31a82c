// A report of 20 runs (copies of the default run: 10 commits on each of two machines) stays ≤ 10 MB
// and opens within 3 s.
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { skipUnlessEnabled, launch, open, report, copyRun, shot, FIXTURE, OUT } from './helpers.mjs';

skipUnlessEnabled();
const runs = [];
for (let k = 0; k < 20; ++k)
  runs.push(copyRun(path.join(FIXTURE, 'default'), path.join(OUT, 'runs', `r${k + 1}`), m => {
    m.git_commit = String(k % 10).repeat(40);
    if (k >= 10) { m.machine.cpu.model_name = 'Second test CPU'; m.machine.cpu.model = 99; }
  }));
const t0 = Date.now();
const file = report(runs, path.join(OUT, 'report'));
const writeMs = Date.now() - t0;
const browser = await launch();
test.after(() => browser.close());

test('20 runs: ≤ 10 MB, interactive within 3 s, no console error, no network request', async () => {
  const bytes = fs.statSync(file).size;
  const o = await open(browser, file);
  const line = `20-run page: ${bytes} bytes, written in ${writeMs} ms; navigation start to interactive ${o.readyMs.toFixed(0)} ms (wall ${o.wallMs} ms)`;
  console.log(line);
  fs.writeFileSync(path.join(OUT, 'scale-size-time.txt'), line + '\n');
  assert.deepEqual(o.errors, []);
  assert.deepEqual(o.blocked, []);
  assert.equal(await o.page.locator('#provenance button.machine-json').count(), 20);
  assert.equal(await o.page.locator('#commits .cpu-group').count(), 2);
  await shot(o.page, 'scale');
  assert.ok(bytes <= 10 * 1024 * 1024, line);
  assert.ok(o.readyMs <= 3000, line);
});
