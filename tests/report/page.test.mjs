// The page of one `tables` run (the default clips, both rates, with the frontier): offline, every chart
// as many points as its CSV has rows, tooltips, codec toggles, the equal-error control, table provenance,
// machine.json one click away; size ≤ 3 MB and interactive within 1 s.
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { skipUnlessEnabled, launch, open, report, readCsv, shot, FIXTURE, OUT } from './helpers.mjs';

skipUnlessEnabled();
const RUN = path.join(FIXTURE, 'default');
const page_file = report([RUN], path.join(OUT, 'default'));
const browser = await launch();
test.after(() => browser.close());
const opened = await open(browser, page_file);
const { page } = opened;

test('loads with no console error and no network request', async () => {
  assert.deepEqual(opened.errors, []);
  assert.deepEqual(opened.blocked, []);
  assert.ok(opened.requests.every(u => u.startsWith('file://')), opened.requests.join(' '));
  for (const id of ['tables', 'frontier', 'machines', 'commits', 'provenance'])
    assert.equal(await page.locator(`section#${id}`).count(), 1, id);
  assert.equal(await page.locator('p.error').count(), 0);
  await shot(page, 'default');
});

// Every frontier folder of the run, as the page's run selector lists them.
const frontiers = [];
for (const folder of ['fps33', 'native'])
  if (fs.existsSync(path.join(RUN, folder, 'frontier', 'frontier.csv'))) frontiers.push(folder);

test('each chart has as many points as its CSV has rows', async () => {
  assert.ok(frontiers.length >= 1);
  const options = await page.locator('#frontier-set option').count();
  assert.equal(options, frontiers.length);
  for (let k = 0; k < frontiers.length; ++k) {
    await page.selectOption('#frontier-set', String(k));
    const rows = readCsv(path.join(RUN, frontiers[k], 'frontier', 'frontier.csv'));
    const groups = {};
    for (const r of rows) (groups[`${r.clip}|${r.fps}`] = groups[`${r.clip}|${r.fps}`] || []).push(r);
    assert.equal(await page.locator('svg.chart').count(), 3 * Object.keys(groups).length);
    const positive = v => v !== '' && Number(v) > 0;
    for (const [key, g] of Object.entries(groups)) {
      const [clip, fps] = key.split('|');
      const expect = {
        'size-max': g.filter(r => positive(r.max_error_cm) && positive(r.bytes)).length,
        'size-def': g.filter(r => positive(r.def_cm) && positive(r.bytes)).length,
        'cost-max': g.filter(r => positive(r.max_error_cm) && positive(r.decode_cost_per_frame)).length};
      assert.equal(expect['size-max'], g.length, `${key}: every row has bytes and a max error`);
      for (const [kind, n] of Object.entries(expect)) {
        const sel = `svg.chart[data-kind="${kind}"][data-clip="${clip}"][data-fps="${fps}"]`;
        assert.equal(await page.locator(`${sel} circle.pt`).count(), n, `${frontiers[k]} ${key} ${kind}`);
        assert.equal(await page.getAttribute(sel, 'data-rows'), String(g.length));
      }
      // Pareto points as frontier.csv flags them.
      const sel = `svg.chart[data-kind="size-max"][data-clip="${clip}"][data-fps="${fps}"] circle.pareto`;
      assert.equal(await page.locator(sel).count(), g.filter(r => r.pareto_max === 'true').length);
    }
  }
  await page.selectOption('#frontier-set', '0');
});

test('hovering a known point shows its codec, bytes and errors', async () => {
  const rows = readCsv(path.join(RUN, frontiers[0], 'frontier', 'frontier.csv'));
  const i = rows.findIndex(r => r.codec === 'mpeg4' && r.settings === 'step=16');
  assert.ok(i >= 0, 'the reduced grid has mpeg4 at step=16');
  const r = rows[i];
  const c = page.locator(`svg.chart[data-kind="size-max"][data-clip="${r.clip}"] circle.pt[data-row="${i}"]`);
  await c.scrollIntoViewIfNeeded();
  await c.hover({force: true});  // another codec's point may lie on top: the tooltip lists every point there
  const all = await page.locator('#tip').innerText();
  const tip = all.split('\n—\n').find(t => t.includes('codec: mpeg4\n') && t.includes('options: step=16\n'));
  assert.ok(tip, all);
  assert.ok(tip.includes('bytes: ' + Number(r.bytes).toLocaleString('en-US')), tip);
  const max = Number(/max error: ([\d.e+-]+) cm/.exec(tip)[1]);
  assert.ok(Math.abs(max - Number(r.max_error_cm)) <= 1e-3 * Number(r.max_error_cm), `${max} vs ${r.max_error_cm}`);
  const def = Number(/DEF: ([\d.e+-]+) cm/.exec(tip)[1]);
  assert.ok(Math.abs(def - Number(r.def_cm)) <= 1e-3 * Number(r.def_cm), `${def} vs ${r.def_cm}`);
  assert.ok(tip.includes(r.decode_cost_source), 'the decode cost names its source');
  await page.mouse.move(0, 0);
});

test('hiding a codec removes its points, showing it brings them back', async () => {
  const all = await page.locator('svg.chart circle.pt').count();
  const mine = await page.locator('svg.chart circle.pt[data-codec="mpeg4"]').count();
  assert.ok(mine > 0);
  await page.locator('input[data-codec-toggle="mpeg4"]').uncheck();
  assert.equal(await page.locator('svg.chart circle.pt[data-codec="mpeg4"]').count(), 0);
  assert.equal(await page.locator('svg.chart circle.pt').count(), all - mine);
  await page.locator('input[data-codec-toggle="mpeg4"]').check();
  assert.equal(await page.locator('svg.chart circle.pt[data-codec="mpeg4"]').count(), mine);
});

test('the "at error E" control gives the bytes of frontier_equal_error.csv', async () => {
  const eq = readCsv(path.join(RUN, frontiers[0], 'frontier', 'frontier_equal_error.csv'));
  const levels = [...new Set(eq.map(r => r.max_error_cm))];
  assert.deepEqual(await page.locator('#equal-error option').allInnerTexts(), levels.map(v => String(Number(v))).sort((a, b) => a - b));
  for (const E of levels) {
    await page.selectOption('#equal-error', String(Number(E)));
    for (const r of eq.filter(x => x.max_error_cm === E)) {
      const cell = page.locator(`table.equal-error[data-clip="${r.clip}"][data-fps="${r.fps}"] tr[data-codec="${r.codec}"] td.bytes`);
      assert.equal(await cell.innerText(), r.bytes === '' ? '–' : r.bytes, `${r.clip} ${r.codec} at ${E} cm`);
    }
  }
});

test('a table cell shows its provenance on hover; a column sorts', async () => {
  const t2 = readCsv(path.join(RUN, 'fps33', 'table2.csv'));
  const prov = Object.fromEntries(readCsv(path.join(RUN, 'fps33', 'provenance.csv')).map(p => [p.code, p.text]));
  const head = Object.keys(t2[0]);
  const col = head.indexOf('mpeg4_decode_cost_per_frame');
  const code = t2[0].mpeg4_decode_cost_source;
  assert.ok(prov[code], `provenance.csv has ${code}`);
  const table = page.locator('table[data-file="fps33/table2.csv"]').first();
  const td = table.locator(`tbody tr[data-row="0"] td[data-col="${col}"]`);
  await td.scrollIntoViewIfNeeded();
  await td.hover();
  const tip = await page.locator('#tip').innerText();
  assert.ok(tip.includes('mpeg4_decode_cost_source'), tip);
  assert.ok(tip.includes(prov[code]), tip);
  // Sorting by raw bytes, descending on the second click: the first row is the largest clip.
  const rawCol = head.indexOf('raw_bytes');
  const th = table.locator(`th[data-col="${rawCol}"]`);
  await th.click();
  await th.click();
  const largest = t2.reduce((a, b) => Number(b.raw_bytes) > Number(a.raw_bytes) ? b : a);
  assert.equal(await table.locator(`tbody tr:first-child td[data-col="${rawCol}"]`).innerText(), largest.raw_bytes);
  await page.mouse.move(0, 0);
});

test('machine.json is one click away', async () => {
  const m = JSON.parse(fs.readFileSync(path.join(RUN, 'machine.json'), 'utf8'));
  const pre = page.locator('pre.machine-json[data-run="0"]');
  assert.equal(await pre.isVisible(), false);
  await page.locator('button.machine-json[data-run="0"]').click();
  assert.equal(await pre.isVisible(), true);
  const text = await pre.innerText();
  assert.ok(text.includes(m.git_commit) && text.includes(m.machine.kernel) && text.includes(m.machine.cpu.model_name));
});

test('size ≤ 3 MB and interactive within 1 s of opening', async () => {
  const bytes = fs.statSync(page_file).size;
  const times = [opened.readyMs];
  for (let k = 0; k < 2; ++k) {
    const o = await open(browser, page_file);
    times.push(o.readyMs);
    await o.context.close();
  }
  times.sort((a, b) => a - b);
  const line = `default run page: ${bytes} bytes; navigation start to interactive: ${times.map(t => t.toFixed(0)).join(', ')} ms (median ${times[1].toFixed(0)})`;
  console.log(line);
  fs.writeFileSync(path.join(OUT, 'default-size-time.txt'), line + '\n');
  assert.ok(bytes <= 3 * 1024 * 1024, line);
  assert.ok(times[1] <= 1000, line);
});
