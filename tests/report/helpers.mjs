// Shared by the browser tests: Debian's chromium driven by playwright-core, the network blocked, and
// the run folders the fixture (make_fixture.sh) made.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

export const BAPBENCH = process.env.BAPBENCH;          // build/bench/bapbench
export const FIXTURE = process.env.REPORT_FIXTURE;     // the folder make_fixture.sh filled
export const OUT = process.env.REPORT_TEST_OUT;        // screenshots and pages of this test

// ctest runs these only with BAPBENCH_BROWSER_TESTS=1 (.ci/run does); otherwise exit 77: skipped.
export function skipUnlessEnabled() {
  if (process.env.BAPBENCH_BROWSER_TESTS !== '1') {
    console.log('skipped: the browser tests run with BAPBENCH_BROWSER_TESTS=1 (.ci/run, or ctest -L browser with it set)');
    process.exit(77);
  }
  for (const [what, p] of [['chromium', '/usr/bin/chromium'], ['bapbench', BAPBENCH], ['the fixture', FIXTURE]])
    if (!p || !fs.existsSync(p)) throw new Error(`${what} not found at ${p} (scripts/setup installs chromium; the fixture test makes the runs)`);
  fs.mkdirSync(OUT, {recursive: true});
}

export async function launch() {
  // Imported here, not at the top: without BAPBENCH_BROWSER_TESTS=1 the tests skip before needing it,
  // on a machine where scripts/setup has not installed it.
  const { chromium } = await import('playwright-core');
  // Playwright gives each launch a fresh, empty user-data dir of its own.
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
}

// Opens a page from disk with every non-file request aborted and recorded, and every console error kept.
export async function open(browser, file, viewport = {width: 1400, height: 1000}) {
  const context = await browser.newContext({viewport});
  const blocked = [], requests = [], errors = [];
  await context.route('**/*', route => {
    const url = route.request().url();
    if (url.startsWith('file://')) return route.continue();
    blocked.push(url);
    return route.abort();
  });
  const page = await context.newPage();
  page.on('request', r => requests.push(r.url()));
  page.on('console', m => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', e => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto('file://' + path.resolve(file));
  await page.waitForSelector('html[data-ready="1"]', {timeout: 30000});
  const wallMs = Date.now() - t0;
  // From navigation start to the page's own "drawn and listening" mark.
  const readyMs = await page.evaluate(() => performance.getEntriesByName('bap-ready')[0].startTime);
  return {context, page, blocked, requests, errors, wallMs, readyMs};
}

export function report(runs, out, extra = []) {
  fs.rmSync(out, {recursive: true, force: true});
  execFileSync(BAPBENCH, ['report', ...runs, '-o', out, ...extra], {stdio: ['ignore', 'pipe', 'inherit']});
  return path.join(out, 'index.html');
}

// RFC 4180 (quoted fields, doubled quotes, CRLF): rows as objects by header.
export function readCsv(file) {
  const text = fs.readFileSync(file, 'utf8');
  const rows = [];
  let row = [], cell = '', q = false;
  for (let i = 0; i < text.length; ++i) {
    const c = text[i];
    if (q) {
      if (c === '"' && text[i + 1] === '"') { cell += '"'; ++i; } else if (c === '"') q = false; else cell += c;
    } else if (c === '"') q = true;
    else if (c === ',') { row.push(cell); cell = ''; }
    else if (c === '\n') { row.push(cell.replace(/\r$/, '')); rows.push(row); row = []; cell = ''; }
    else cell += c;
  }
  if (cell !== '' || row.length) { row.push(cell); rows.push(row); }
  const [head, ...body] = rows;
  return body.map(r => Object.fromEntries(head.map((h, k) => [h, r[k]])));
}

export function writeCsv(file, rows) {
  const head = Object.keys(rows[0]);
  const esc = v => /[",\r\n]/.test(v) ? '"' + v.replace(/"/g, '""') + '"' : v;
  fs.writeFileSync(file, [head, ...rows.map(r => head.map(h => r[h]))].map(r => r.map(esc).join(',')).join('\r\n') + '\r\n');
}

// A copy of a run folder, its machine.json edited by `edit(json)`.
export function copyRun(from, to, edit) {
  fs.rmSync(to, {recursive: true, force: true});
  fs.cpSync(from, to, {recursive: true});
  const m = JSON.parse(fs.readFileSync(path.join(to, 'machine.json'), 'utf8'));
  if (edit) edit(m);
  fs.writeFileSync(path.join(to, 'machine.json'), JSON.stringify(m, null, 2));
  return to;
}

export async function shot(page, name) {
  for (const id of ['tables', 'frontier', 'machines', 'commits', 'provenance']) {
    const sec = page.locator('#' + id);
    await sec.screenshot({path: path.join(OUT, `${name}-${id}.png`)});
  }
}

// A browser, the page opened (closed after the file's tests), and the first check every page gets.
export async function openTested(test, assert, file) {
  const browser = await launch();
  test.after(() => browser.close());
  const opened = await open(browser, file);
  test('loads offline with no console error and no network request', () => {
    assert.deepEqual(opened.errors, []);
    assert.deepEqual(opened.blocked, []);
    assert.ok(opened.requests.every(u => u.startsWith('file://')), opened.requests.join(' '));
  });
  return {browser, opened, page: opened.page};
}
