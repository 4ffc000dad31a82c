// Three runs from two machines: the second machine is a copy of a run whose machine.json names
// another CPU. Both CPUs side by side, one chart per decode cell, compare's verdicts beside run B.
import test from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { skipUnlessEnabled, openTested, report, readCsv, copyRun, shot, BAPBENCH, FIXTURE, OUT } from './helpers.mjs';

skipUnlessEnabled();
const JOG = path.join(FIXTURE, 'jog');
const a1 = copyRun(JOG, path.join(OUT, 'runs', 'epyc-1'));
const a2 = copyRun(JOG, path.join(OUT, 'runs', 'epyc-2'), m => { m.date = '2026-12-25T03:00:00Z'; });
const b = copyRun(JOG, path.join(OUT, 'runs', 'graviton'), m => {
  m.machine.cpu.model_name = 'ARM Neoverse N1 (test copy)';
  m.machine.cpu.vendor = 'ARM';
  m.machine.cpu.family = 8;
  m.machine.cpu.model = 3340;
});
const cpuA = JSON.parse(fs.readFileSync(path.join(a1, 'machine.json'), 'utf8')).machine.cpu.model_name;
const compareCsv = path.join(OUT, 'compare.csv');
execFileSync(BAPBENCH, ['compare', a1, b, '-o', compareCsv], {stdio: ['ignore', 'ignore', 'inherit']});
const file = report([a1, a2, b], path.join(OUT, 'report'), ['--compare', compareCsv]);
const { page } = await openTested(test, assert, file);

test('both CPUs are shown, in one table and one chart per decode cell', async () => {
  const cpus = await page.locator('#machines ul.cpus li').allInnerTexts();
  assert.equal(cpus.length, 2);
  assert.ok(cpus.some(t => t.startsWith(cpuA) && t.includes('epyc-1') && t.includes('epyc-2')), cpus.join(' | '));
  assert.ok(cpus.some(t => t.startsWith('ARM Neoverse N1 (test copy)') && t.includes('graviton')), cpus.join(' | '));
  const heads = await page.locator('#machines table.cells thead th[data-run]').allInnerTexts();
  assert.equal(heads.length, 3);
  assert.ok(heads[2].includes('ARM Neoverse N1 (test copy)'));
  // One chart per cell of the chosen folder and measure, each with a point per run.
  const measure = await page.inputValue('#machines-measure');
  const [m] = measure.split(' ');
  const samples = readCsv(path.join(JOG, 'fps33', 'samples.csv'));
  const cells = new Set(samples.filter(r => r.measure === m).map(r => `${r.clip}|${r.codec}`));
  assert.equal(await page.locator('#machines figure.cellchart').count(), cells.size);
  const first = page.locator('#machines figure.cellchart').first();
  assert.equal(await first.locator('g.ipt').count(), 3);
  await shot(page, 'machines');
});

test("compare's verdicts stand beside run B's cells", async () => {
  const rows = readCsv(compareCsv);
  const measure = (await page.inputValue('#machines-measure')).split(' ')[0];
  const mine = rows.filter(r => r.folder === 'fps33' && r.measure === measure);
  assert.ok(mine.length > 0);
  const verdicts = await page.locator('#machines table.cells td[data-run="2"] div.verdict').allInnerTexts();
  assert.equal(verdicts.length, mine.length);
  for (const r of mine) assert.ok(verdicts.some(v => v.startsWith(r.verdict)), `${r.codec}: ${r.verdict}`);
});
