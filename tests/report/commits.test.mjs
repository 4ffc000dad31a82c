// Five commits with one injected step: copies of one run, each with its own commit and its samples
// jittered (a fixed ±2 % pattern), mpeg4's decode samples ×1.5 from the third commit on. The page
// marks a change point at the third commit, for mpeg4's cells only, and at no other commit.
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { skipUnlessEnabled, openTested, report, readCsv, writeCsv, copyRun, shot, FIXTURE, OUT } from './helpers.mjs';

skipUnlessEnabled();
const JOG = path.join(FIXTURE, 'jog');
const commits = ['1111', '2222', '3333', '4444', '5555'].map(c => c.repeat(10));
const runs = commits.map((c, k) => {
  const dir = copyRun(JOG, path.join(OUT, 'runs', `c${k + 1}`), m => { m.git_commit = c; });
  for (const folder of ['fps33', 'native']) {
    const f = path.join(dir, folder, 'samples.csv');
    if (!fs.existsSync(f)) continue;
    const rows = readCsv(f);
    rows.forEach((r, i) => {
      let v = Number(r.value) * (1 + 0.02 * Math.sin(12.9898 * (i + 1) * (k + 1)));
      if (k >= 2 && r.codec === 'mpeg4' && r.measure.startsWith('decode_')) v *= 1.5;
      r.value = String(v);
    });
    writeCsv(f, rows);
  }
  return dir;
});
// callgrind counts of two of the commits, as `bapbench profile` writes them (the columns the page reads).
const profiles = [[commits[0], 1000.5], [commits[2], 1500.25]].map(([c, v], k) => {
  const f = path.join(OUT, `profile-${k}.csv`);
  writeCsv(f, [{codec: 'mpeg4', clip: '02_03', instructions_per_frame: String(v), instructions_source: 'measured:valgrind callgrind Ir'}]);
  return ['--profile', `${c}=${f}`];
}).flat();
const file = report(runs, path.join(OUT, 'report'), profiles);
const { page } = await openTested(test, assert, file);

test('the commits are listed in the order given', async () => {
  const listed = await page.locator('#commits ol.commits li').evaluateAll(ls => ls.map(l => l.dataset.commit));
  assert.deepEqual(listed, commits);
});

test('one change point per mpeg4 decode cell, at the third commit, and none elsewhere', async () => {
  const items = await page.locator('#commits ul.change-points li').evaluateAll(ls => ls.map(l => [l.dataset.commit, l.dataset.cell]));
  const samples = readCsv(path.join(JOG, 'fps33', 'samples.csv'));
  const mpeg4Cells = new Set(samples.filter(r => r.codec === 'mpeg4' && r.measure.startsWith('decode_')).map(r => `fps33|${r.clip}|mpeg4|${r.measure}`));
  assert.ok(mpeg4Cells.size >= 1);
  assert.deepEqual(new Set(items.map(i => i[1])), mpeg4Cells, JSON.stringify(items));
  assert.equal(items.length, mpeg4Cells.size);
  for (const [commit] of items) assert.equal(commit, commits[2]);
  // In the chart of the cell the filters show first, the change line sits at the third commit.
  await page.selectOption('#commits-0-measure', {label: (await page.locator('#commits-0-measure option').allInnerTexts()).find(t => t.startsWith('decode_cpu_ns_per_frame'))});
  const fig = page.locator('#commits figure.cellchart[data-cell$="|mpeg4|decode_cpu_ns_per_frame"]');
  assert.equal(await fig.locator('line.change').count(), 1);
  assert.ok((await fig.locator('text.change-label').textContent()).startsWith(commits[2].slice(0, 8)));
  assert.equal(await page.locator('#commits figure.cellchart:not([data-cell*="|mpeg4|"]) line.change:not(.weak)').count(), 0);
  await shot(page, 'commits');
});

test('callgrind counts per commit, in commit order', async () => {
  const heads = await page.locator('#commits table.profile thead th code').allInnerTexts();
  assert.deepEqual(heads, [commits[0].slice(0, 8), commits[2].slice(0, 8)]);
  const cells = await page.locator('#commits table.profile tbody tr:first-child td.num').allInnerTexts();
  assert.deepEqual(cells, ['1,000.5', '1,500.25']);
});
