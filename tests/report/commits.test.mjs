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
const file = report(runs, path.join(OUT, 'report'));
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
