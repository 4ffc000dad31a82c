// bapbench report page: draws the tables and charts from the JSON in #bap-data, as plain DOM and SVG.
// No library, no network: everything the page shows is in this file. Values are shown as the run
// folders hold them; where a figure is missing the page says why instead of drawing one.
(function () {
  'use strict';
  performance.mark('bap-script');
  const D = JSON.parse(document.getElementById('bap-data').textContent);
  performance.mark('bap-parsed');
  const SVG = 'http://www.w3.org/2000/svg';
  const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2',
                  '#7f7f7f', '#bcbd22', '#393b79', '#637939', '#843c39', '#7b4173'];

  // ---- small helpers -------------------------------------------------------------------------
  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) {
      if (k === 'class') e.className = attrs[k];
      else if (k === 'text') e.textContent = attrs[k];
      else if (k.startsWith('on')) e.addEventListener(k.slice(2), attrs[k]);
      else if (attrs[k] !== undefined && attrs[k] !== null) e.setAttribute(k, attrs[k]);
    }
    for (const c of kids.flat()) if (c !== null && c !== undefined) e.append(c instanceof Node ? c : String(c));
    return e;
  }
  function svg(tag, attrs) {
    const e = document.createElementNS(SVG, tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    return e;
  }
  function fmt(v, digits) {
    if (v === null || v === undefined || v === '') return '–';
    if (typeof v !== 'number') return String(v);
    if (!isFinite(v)) return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a >= 1e7 || a < 1e-3)) return v.toExponential(2);
    return Number(v.toPrecision(digits || 4)).toLocaleString('en-US', {maximumFractionDigits: 6});
  }
  // Markup is built as text and parsed once (innerHTML): thousands of cells and points cost a
  // fraction of what one createElement each would. Every value goes through esc().
  const ESC = {'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;'};
  function esc(v) { return String(v).replace(/[&<>"']/g, c => ESC[c]); }
  function attrs(a) {
    let out = '';
    for (const k in a) if (a[k] !== null && a[k] !== undefined) out += ` ${k}="${esc(a[k])}"`;
    return out;
  }
  function tag(name, a, inner) { return `<${name}${attrs(a || {})}>${inner === undefined ? '' : inner}</${name}>`; }
  function fromMarkup(html) {
    const t = document.createElement('template');
    t.innerHTML = html;
    return t.content.firstElementChild;
  }
  function fmtInt(v) { return v === null || v === undefined || v === '' ? '–' : Math.round(Number(v)).toLocaleString('en-US'); }
  function short(c) { return c && c.length > 12 && c !== 'unknown' ? c.slice(0, 12) : c; }
  const codecColor = {};
  function color(codec) {
    if (!(codec in codecColor)) codecColor[codec] = COLORS[Object.keys(codecColor).length % COLORS.length];
    return codecColor[codec];
  }

  // One tooltip for the page: lines of [label, value] or plain strings.
  const tip = el('div', {id: 'tip', role: 'tooltip'});
  document.body.append(tip);
  function showTip(ev, lines) {
    tip.replaceChildren(...lines.map(l => Array.isArray(l)
      ? el('div', null, el('b', null, l[0] + ': '), String(l[1])) : el('div', null, String(l))));
    tip.style.display = 'block';
    const pad = 14, w = tip.offsetWidth, h = tip.offsetHeight;
    let x = ev.clientX + pad, y = ev.clientY + pad;
    if (x + w > window.innerWidth) x = Math.max(0, ev.clientX - w - pad);
    if (y + h > window.innerHeight) y = Math.max(0, ev.clientY - h - pad);
    tip.style.left = x + 'px';
    tip.style.top = y + 'px';
  }
  function hideTip() { tip.style.display = 'none'; }

  // ---- axes and charts -----------------------------------------------------------------------
  function logTicks(lo, hi) {
    const out = [];
    const a = Math.floor(Math.log10(lo)), b = Math.ceil(Math.log10(hi));
    const steps = b - a <= 2 ? [1, 2, 5] : [1];
    for (let e = a; e <= b; ++e)
      for (const s of steps) {
        const v = s * Math.pow(10, e);
        if (v >= lo && v <= hi) out.push(v);
      }
    return out;
  }
  function linTicks(lo, hi) {
    const span = hi - lo || Math.abs(hi) || 1;
    const step0 = Math.pow(10, Math.floor(Math.log10(span / 4)));
    const step = [1, 2, 5, 10].map(m => m * step0).find(s => span / s <= 6);
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
    return out;
  }
  // A scale over [lo, hi] (log or linear) onto [a, b] pixels, padded by 6 % of the span.
  function scale(lo, hi, a, b, log) {
    if (log) {
      let l = Math.log10(lo), h = Math.log10(hi);
      if (h - l < 1e-9) { l -= 0.5; h += 0.5; }
      const p = (h - l) * 0.06;
      l -= p; h += p;
      const f = v => a + (Math.log10(v) - l) / (h - l) * (b - a);
      f.lo = Math.pow(10, l); f.hi = Math.pow(10, h); f.ticks = () => logTicks(f.lo, f.hi);
      return f;
    }
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { lo -= Math.abs(lo) * 0.1 || 1; hi += Math.abs(hi) * 0.1 || 1; }
    const p = (hi - lo) * 0.06;
    lo -= p; hi += p;
    const f = v => a + (v - lo) / (hi - lo) * (b - a);
    f.lo = lo; f.hi = hi; f.ticks = () => linTicks(lo, hi);
    return f;
  }
  function axes(sx, sy, W, H, M, xlabel, ylabel) {
    let o = tag('rect', {x: M.l, y: M.t, width: W - M.l - M.r, height: H - M.t - M.b, class: 'plot'});
    for (const v of sx.ticks()) {
      const x = sx(v).toFixed(1);
      o += tag('line', {x1: x, x2: x, y1: M.t, y2: H - M.b, class: 'grid'});
      o += tag('text', {x, y: H - M.b + 13, class: 'tick', 'text-anchor': 'middle'}, esc(fmt(v, 3)));
    }
    for (const v of sy.ticks()) {
      const y = sy(v).toFixed(1);
      o += tag('line', {x1: M.l, x2: W - M.r, y1: y, y2: y, class: 'grid'});
      o += tag('text', {x: M.l - 4, y: Number(y) + 3, class: 'tick', 'text-anchor': 'end'}, esc(fmt(v, 3)));
    }
    const my = (M.t + H - M.b) / 2;
    o += tag('text', {x: (M.l + W - M.r) / 2, y: H - 4, class: 'label', 'text-anchor': 'middle'}, esc(xlabel));
    o += tag('text', {x: 12, y: my, class: 'label', 'text-anchor': 'middle', transform: `rotate(-90 12 ${my})`}, esc(ylabel));
    return o;
  }

  // ---- section: Tables 1–3 -------------------------------------------------------------------
  function numericColumn(rows, c) {
    let any = false;
    for (const r of rows) {
      if (r[c] === '') continue;
      if (isNaN(Number(r[c]))) return false;
      any = true;
    }
    return any;
  }
  function cellProvenance(t, prov, r, c) {
    const name = t.header[c], v = t.rows[r][c];
    const clipCol = t.header.indexOf('clip');
    const lines = [[t.file, `column ${name}` + (clipCol >= 0 ? `, clip ${t.rows[r][clipCol]}` : '')]];
    lines.push(['value', v === '' ? '(empty)' : v]);
    const describe = code => {
      const p = prov[code];
      return p ? `${p[0]}: ${p[1]}` : code;
    };
    if (name.endsWith('_source')) {
      lines.push(['provenance', v === '' ? '(none given)' : describe(v)]);
    } else if (t.source_col[c] >= 0) {
      const code = t.rows[r][t.source_col[c]];
      lines.push(['source column', t.header[t.source_col[c]]]);
      lines.push(['provenance', code === '' ? '(empty source cell)' : describe(code)]);
    } else {
      lines.push(['provenance', 'no *_source column names this column: a figure bapbench computes ' +
        'deterministically (sizes, errors, QCPs, counts), the same on every machine']);
      const others = t.header.filter((h, i) => h.endsWith('_source') && !t.source_col.includes(i));
      if (others.length) lines.push(['this table\'s other sources', others.map(h => `${h} = ${describe(t.rows[r][t.header.indexOf(h)])}`).join('; ')]);
    }
    return lines;
  }
  function renderTable(t, prov) {
    const wrap = el('div', {class: 'scroll'});
    const table = el('table', {class: 'data sortable', 'data-file': t.file});
    const head = el('tr');
    head.innerHTML = t.header.map((h, c) => tag('th', {'data-col': c, title: 'sort by ' + h}, esc(h))).join('');
    const tbody = el('tbody');
    let order = t.rows.map((_, i) => i), sortCol = -1, dir = 1;
    function fill() {
      tbody.innerHTML = order.map(r => `<tr data-row="${r}">` + t.rows[r].map((v, c) =>
        v === '' ? `<td data-col="${c}" class="empty"></td>` : `<td data-col="${c}">${esc(v)}</td>`).join('') + '</tr>').join('');
    }
    head.addEventListener('click', ev => {
      const th = ev.target.closest('th');
      if (!th) return;
      const c = Number(th.dataset.col);
      dir = sortCol === c ? -dir : 1;
      sortCol = c;
      const num = numericColumn(t.rows, c);
      order.sort((a, b) => {
        const x = t.rows[a][c], y = t.rows[b][c];
        if (x === '' || y === '') return (x === '') - (y === '');
        return dir * (num ? Number(x) - Number(y) : x.localeCompare(y));
      });
      head.querySelectorAll('th').forEach(e => e.classList.remove('asc', 'desc'));
      th.classList.add(dir > 0 ? 'asc' : 'desc');
      fill();
    });
    tbody.addEventListener('mouseover', ev => {
      const td = ev.target.closest('td');
      if (!td) return;
      showTip(ev, cellProvenance(t, prov, Number(td.parentNode.dataset.row), Number(td.dataset.col)));
    });
    tbody.addEventListener('mouseleave', hideTip);
    fill();
    table.append(el('thead', null, head), tbody);
    wrap.append(table);
    return wrap;
  }
  function sectionTables(sec) {
    const runs = D.runs.filter(r => r.folders.length);
    if (!runs.length) { sec.append(el('p', null, 'No `tables` run given (only frontier runs).')); return; }
    sec.append(el('p', {class: 'note'}, 'Click a column head to sort; hover a cell for where it comes from ' +
      '(its *_source column and provenance.csv).'));
    runs.forEach((r, k) => {
      const det = el('details', {class: 'run-tables', 'data-run': r.id});
      det.append(el('summary', null, `${r.name}: ${r.cpu}, commit ${r.commit_label}, ${r.date}`));
      let drawn = false;
      const draw = () => {
        if (drawn) return;
        drawn = true;
        for (const f of r.folders)
          for (const t of f.tables) {
            det.append(el('h4', null, `${r.name}/${t.file}`));
            det.append(renderTable(t, f.provenance));
          }
      };
      det.addEventListener('toggle', () => { if (det.open) draw(); });
      if (k === 0) { det.open = true; draw(); }
      sec.append(det);
    });
  }

  // ---- section: the frontier -----------------------------------------------------------------
  function frontierSets() {
    const out = [];
    for (const r of D.runs)
      for (const f of r.frontiers) {
        // Text cells arrive as indices into f.strings (report_data.cpp interns them).
        const text = new Set(f.text_columns.map(c => f.columns.indexOf(c)));
        f.rows = f.rows.map(row => row.map((v, k) => text.has(k) ? f.strings[v] : v));
        out.push({run: r, f});
      }
    return out;
  }
  function paretoOf(points) {  // on (x, y), both smaller is better: no other point ≤ in both, < in one
    const on = new Set();
    for (const p of points) {
      if (!points.some(q => q !== p && q.x <= p.x && q.y <= p.y && (q.x < p.x || q.y < p.y))) on.add(p);
    }
    return on;
  }
  function sectionFrontier(sec) {
    const sets = frontierSets();
    if (!sets.length) { sec.append(el('p', null, 'No run given holds a frontier (frontier.csv).')); return; }
    const controls = el('div', {class: 'controls'});
    const pick = el('select', {id: 'frontier-set'});
    sets.forEach((s, i) => pick.append(el('option', {value: i}, `${s.run.name}/${s.f.path}  (${s.run.cpu}, ${s.run.commit_label})`)));
    const levelPick = el('select', {id: 'equal-error'});
    const toggles = el('div', {class: 'toggles'});
    controls.append(el('label', null, 'run ', pick), el('label', null, ' at max error E = ', levelPick, ' cm'), toggles);
    sec.append(controls);
    sec.append(el('p', {class: 'note'}, 'Each codec is a series (tick a box to show or hide it). A ringed point is on its ' +
      'chart\'s Pareto set: bytes against max error and against DEF from frontier.csv\'s pareto_max and pareto_def; ' +
      'decode cost against max error computed here from those two columns. Hover a point for its figures. ' +
      'Axes are logarithmic.'));
    const body = el('div');
    sec.append(body);
    const hidden = new Set();
    let cur = null;

    function select(i) {
      cur = sets[i];
      const f = cur.f, col = {};
      f.columns.forEach((c, k) => { col[c] = k; });
      const codecs = [...new Set(f.rows.map(r => r[col.codec]))];
      toggles.replaceChildren(...codecs.map(c => el('label', {class: 'toggle'},
        el('input', {type: 'checkbox', 'data-codec-toggle': c, checked: hidden.has(c) ? null : '',
                     onchange: ev => { if (ev.target.checked) hidden.delete(c); else hidden.add(c); draw(); }}),
        el('span', {class: 'swatch', style: `background:${color(c)}`}), c)));
      const levels = f.equal_error ? [...new Set(f.equal_error.rows.map(r => r.max_error_cm))].sort((a, b) => a - b) : [];
      levelPick.replaceChildren(...levels.map(v => el('option', {value: v}, String(v))));
      levelPick.disabled = !levels.length;
      if (levels.includes(1)) levelPick.value = '1';
      draw();
    }
    function draw() {
      const f = cur.f, col = {};
      f.columns.forEach((c, k) => { col[c] = k; });
      const groups = [];
      const byKey = {};
      f.rows.forEach((r, i) => {
        const key = r[col.clip] + '|' + r[col.fps];
        if (!byKey[key]) { byKey[key] = {clip: r[col.clip], motion: r[col.motion], fps: r[col.fps], rows: []}; groups.push(byKey[key]); }
        byKey[key].rows.push(i);
      });
      const frag = document.createDocumentFragment();
      for (const g of groups) {
        const box = el('div', {class: 'fgroup', 'data-clip': g.clip, 'data-fps': g.fps});
        box.append(el('h3', null, `${g.motion} (${g.clip}) at ${g.fps} fps: ${g.rows.length} points`));
        const charts = el('div', {class: 'charts'});
        charts.append(frontierChart(f, col, g, 'size-max', 'max_error_cm', 'bytes', 'pareto_max', 'max joint error (cm)', 'bytes'));
        charts.append(frontierChart(f, col, g, 'size-def', 'def_cm', 'bytes', 'pareto_def', 'DEF (cm)', 'bytes'));
        const units = [...new Set(g.rows.map(i => f.rows[i][col.decode_cost_unit]).filter(u => u))];
        charts.append(frontierChart(f, col, g, 'cost-max', 'max_error_cm', 'decode_cost_per_frame', null,
          'max joint error (cm)', `decode cost per frame (${units.join(', ') || 'no unit'})`));
        box.append(charts);
        box.append(equalErrorTable(f, col, g));
        frag.append(box);
      }
      body.replaceChildren(frag);
    }
    function frontierChart(f, col, g, kind, xk, yk, paretoKey, xlabel, ylabel) {
      const W = 380, H = 270, M = {l: 62, r: 10, t: 10, b: 34};
      const all = [], skipped = {};
      let unit = null;
      if (kind === 'cost-max') {  // one unit per chart: the most common one
        const count = {};
        for (const i of g.rows) { const u = f.rows[i][col.decode_cost_unit]; if (u) count[u] = (count[u] || 0) + 1; }
        unit = Object.keys(count).sort((a, b) => count[b] - count[a])[0] || null;
      }
      for (const i of g.rows) {
        const r = f.rows[i], x = r[col[xk]], y = r[col[yk]];
        if (!(x > 0) || !(y > 0)) {
          const why = y === null ? (r[col.decode_cost_source] || 'no value') : 'not positive (log axis)';
          skipped[why] = (skipped[why] || 0) + 1;
          continue;
        }
        if (unit && r[col.decode_cost_unit] !== unit) { skipped['in ' + r[col.decode_cost_unit]] = (skipped['in ' + r[col.decode_cost_unit]] || 0) + 1; continue; }
        all.push({x, y, i, codec: r[col.codec], flag: paretoKey ? r[col[paretoKey]] : false});
      }
      if (!paretoKey) { const on = paretoOf(all); for (const p of all) p.flag = on.has(p); }
      const svgAttrs = {xmlns: SVG, class: 'chart', width: W, height: H, viewBox: `0 0 ${W} ${H}`, 'data-kind': kind,
                        'data-clip': g.clip, 'data-fps': g.fps, 'data-rows': g.rows.length};
      const shown = [];
      let body;
      if (!all.length) {
        body = tag('text', {x: W / 2, y: H / 2, 'text-anchor': 'middle', class: 'label'}, 'nothing to draw');
      } else {
        const xs = all.map(p => p.x), ys = all.map(p => p.y);
        const sx = scale(Math.min(...xs), Math.max(...xs), M.l, W - M.r, true);
        const sy = scale(Math.min(...ys), Math.max(...ys), H - M.b, M.t, true);
        body = axes(sx, sy, W, H, M, xlabel, ylabel);
        for (const p of all) {
          if (hidden.has(p.codec)) continue;
          p.px = sx(p.x); p.py = sy(p.y);
          shown.push(p);
          body += tag('circle', {cx: p.px.toFixed(1), cy: p.py.toFixed(1), r: p.flag ? 4.5 : 3, fill: color(p.codec),
                                 class: 'pt' + (p.flag ? ' pareto' : ''), 'data-codec': p.codec, 'data-row': p.i});
        }
        svgAttrs['data-drawn'] = shown.length;
      }
      const s = fromMarkup(tag('svg', svgAttrs, body));
      // Every point under the cursor (within 5 px: codecs often share a spot), not just the top one.
      s.addEventListener('mouseover', ev => {
        const c = ev.target.closest('circle.pt');
        if (!c) return;
        const at = shown.find(p => p.i === Number(c.dataset.row));
        const near = shown.filter(p => Math.hypot(p.px - at.px, p.py - at.py) <= 5).slice(0, 6);
        showTip(ev, near.flatMap((p, k) => (k ? ['—'] : []).concat(pointLines(f, col, p.i))));
      });
      s.addEventListener('mouseout', ev => { if (ev.target.closest('circle.pt')) hideTip(); });
      const fig = el('figure', {class: 'chart'}, s);
      const miss = Object.entries(skipped).map(([why, n]) => `${n} not drawn: ${why}`);
      fig.append(el('figcaption', null, `${all.length} of ${g.rows.length} points` + (miss.length ? '; ' + miss.join('; ') : '')));
      return fig;
    }
    function pointLines(f, col, i) {
      const r = f.rows[i], v = k => r[col[k]];
      return [
        ['codec', v('codec')], ['options', v('settings') || '(defaults)'],
        ['bytes', fmtInt(v('bytes'))], ['max error', fmt(v('max_error_cm')) + ' cm'], ['DEF', fmt(v('def_cm')) + ' cm'],
        ['p99 / RMS error', `${fmt(v('p99_cm'))} / ${fmt(v('rms_cm'))} cm`],
        ['decode cost', v('decode_cost_per_frame') === null ? `– (${v('decode_cost_source')})`
          : `${fmt(v('decode_cost_per_frame'))} ${v('decode_cost_unit')} per frame (${v('decode_cost_source')})`],
        ['sample cost', v('sample_ns_per_pose') === null ? `– (${v('sample_ns_source')})`
          : `${fmt(v('sample_ns_per_pose'))} ns per pose (${v('sample_ns_source')})` + (v('sample_cost') ? '; ' + v('sample_cost') : '')],
        ['Pareto', `bytes–max error: ${v('pareto_max') ? 'yes' : 'no'}; bytes–DEF: ${v('pareto_def') ? 'yes' : 'no'}`],
        [cur.run.name, `${f.file}, row ${i + 2}`]];
    }
    function equalErrorTable(f, col, g) {
      const box = el('div', {class: 'eqerr'});
      if (!f.equal_error) { box.append(el('p', {class: 'note'}, 'No frontier_equal_error.csv in this run.')); return box; }
      const E = Number(levelPick.value);
      const rows = f.equal_error.rows.filter(r => r.clip === g.clip && r.fps === String(g.fps) && r.max_error_cm === E);
      const table = el('table', {class: 'data equal-error', 'data-clip': g.clip, 'data-fps': g.fps, 'data-error': E});
      table.append(el('thead', null, el('tr', null, el('th', null, 'codec'), el('th', null, `bytes at ${E} cm`),
        el('th', null, 'decode cost per frame (the points it is read between)'), el('th', null, 'note'))));
      const tb = el('tbody');
      for (const r of rows) {
        const cost = r.points.map(p => {
          const pr = f.rows[p.row];
          const c = pr[col.decode_cost_per_frame];
          return c === null ? `– at ${p.settings} (${pr[col.decode_cost_source]})` : `${fmt(c)} ${pr[col.decode_cost_unit]} at ${p.settings}`;
        }).join('; ') || '–';
        tb.append(el('tr', {'data-codec': r.codec, class: hidden.has(r.codec) ? 'dim' : null},
          el('td', null, el('span', {class: 'swatch', style: `background:${color(r.codec)}`}), r.codec),
          el('td', {class: 'bytes num'}, r.bytes === '' ? '–' : r.bytes), el('td', {class: 'cost'}, cost),
          el('td', {class: 'note'}, r.note)));
      }
      table.append(tb);
      box.append(el('h4', null, `At max error ${E} cm (${f.equal_error.file})`), table);
      return box;
    }
    pick.addEventListener('change', () => select(Number(pick.value)));
    levelPick.addEventListener('change', draw);
    select(0);
  }

  // ---- interval charts (machines, commits) ---------------------------------------------------
  // points: [{x (index), label, median, lo, hi, min, max, note}]; marks: [{x, label}] vertical lines
  // drawn just before x.
  function intervalChart(points, opts) {
    const W = opts.width || 300, H = opts.height || 180, M = {l: 58, r: 8, t: 16, b: opts.rotate ? 54 : 30};
    const svgAttrs = {xmlns: SVG, class: 'cellchart', width: W, height: H, viewBox: `0 0 ${W} ${H}`};
    const vals = [];
    for (const p of points) for (const k of ['median', 'lo', 'hi']) if (typeof p[k] === 'number') vals.push(p[k]);
    if (!vals.length) return fromMarkup(tag('svg', svgAttrs, ''));
    const n = Math.max(...points.map(p => p.x)) + 1;
    const sy = scale(Math.min(...vals), Math.max(...vals), H - M.b, M.t, false);
    const step = (W - M.l - M.r) / Math.max(1, n);
    const sx = i => M.l + step * (i + 0.5);
    let o = tag('rect', {x: M.l, y: M.t, width: W - M.l - M.r, height: H - M.t - M.b, class: 'plot'});
    for (const v of sy.ticks()) {
      const y = sy(v).toFixed(1);
      o += tag('line', {x1: M.l, x2: W - M.r, y1: y, y2: y, class: 'grid'});
      o += tag('text', {x: M.l - 4, y: Number(y) + 3, class: 'tick', 'text-anchor': 'end'}, esc(fmt(v, 3)));
    }
    (opts.labels || []).forEach((l, i) => {
      if (n > 12 && i % Math.ceil(n / 12)) return;
      const x = sx(i).toFixed(1), y = H - M.b + 12;
      o += tag('text', {x, y, class: 'tick', 'text-anchor': opts.rotate ? 'end' : 'middle',
                        transform: opts.rotate ? `rotate(-35 ${x} ${y})` : null}, esc(l));
    });
    const my = (M.t + H - M.b) / 2;
    o += tag('text', {x: 10, y: my, class: 'label', 'text-anchor': 'middle', transform: `rotate(-90 10 ${my})`}, esc(opts.ylabel || ''));
    for (const m of opts.marks || []) {
      const x = (sx(m.x) - step / 2).toFixed(1);
      o += tag('line', {x1: x, x2: x, y1: M.t, y2: H - M.b, class: 'change' + (m.weak ? ' weak' : '')});
      o += tag('text', {x: Number(x) + 2, y: M.t - 4, class: 'change-label'}, esc(m.label));
    }
    if (opts.line) {
      const d = points.filter(p => typeof p.median === 'number').map((p, k) => `${k ? 'L' : 'M'}${sx(p.x).toFixed(1)},${sy(p.median).toFixed(1)}`).join('');
      o += tag('path', {d, class: 'series'});
    }
    points.forEach((p, k) => {
      if (typeof p.median !== 'number') return;
      const x = sx(p.x).toFixed(1);
      let g = '';
      if (typeof p.lo === 'number') g += tag('line', {x1: x, x2: x, y1: sy(p.lo).toFixed(1), y2: sy(p.hi).toFixed(1), class: 'ci'});
      g += tag('circle', {cx: x, cy: sy(p.median).toFixed(1), r: 3.5, fill: p.color || '#1f77b4'});
      if (p.mark) g += tag('text', {x, y: (sy(typeof p.hi === 'number' ? p.hi : p.median) - 5).toFixed(1),
                                    class: 'verdict ' + p.mark, 'text-anchor': 'middle'}, esc(p.mark));
      o += tag('g', {class: 'ipt', 'data-x': p.x, 'data-k': k}, g);
    });
    const s = fromMarkup(tag('svg', svgAttrs, o));
    s.addEventListener('mouseover', ev => {
      const g = ev.target.closest('g.ipt');
      if (g) showTip(ev, points[Number(g.dataset.k)].tip || []);
    });
    s.addEventListener('mouseout', ev => { if (ev.target.closest('g.ipt')) hideTip(); });
    return s;
  }
  function intervalText(p, unit) {
    if (typeof p.median !== 'number') return '–';
    const ci = typeof p.lo === 'number' ? ` [${fmt(p.lo)}, ${fmt(p.hi)}]` : ' (no 95 % interval: n < 6)';
    return `${fmt(p.median)}${ci} ${unit}, n = ${p.n}`;
  }
  function filterControls(cells, onChange, idPrefix) {
    const folders = [...new Set(cells.map(c => c.folder))];
    const measures = [...new Set(cells.map(c => c.measure + ' (' + c.unit + ')'))];
    const fsel = el('select', {id: idPrefix + '-folder'}, folders.map(f => el('option', {value: f}, f)));
    const msel = el('select', {id: idPrefix + '-measure'}, measures.map(m => el('option', {value: m}, m)));
    const pref = measures.find(m => m.startsWith('decode_cpu_ns_per_frame')) || measures.find(m => m.startsWith('decode_cycles')) || measures[0];
    if (pref) msel.value = pref;
    const box = el('div', {class: 'controls'}, el('label', null, 'folder ', fsel), el('label', null, ' measure ', msel));
    const get = () => cells.filter(c => c.folder === fsel.value && c.measure + ' (' + c.unit + ')' === msel.value);
    fsel.addEventListener('change', () => onChange(get()));
    msel.addEventListener('change', () => onChange(get()));
    return {box, get};
  }

  // ---- section: machines side by side -------------------------------------------------------
  function sectionMachines(sec) {
    const M = D.machines;
    const tablesRuns = D.runs.filter(r => r.kind === 'tables');
    if (!M.cells.length) { sec.append(el('p', null, 'No `tables` run with decode timings given.')); return; }
    const cpus = {};
    for (const r of tablesRuns) (cpus[r.cpu] = cpus[r.cpu] || []).push(r.name);
    sec.append(el('ul', {class: 'cpus'}, Object.entries(cpus).map(([cpu, names]) =>
      el('li', {'data-cpu': cpu}, el('b', null, cpu), `: ${names.join(', ')}`))));
    for (const f of M.compare_files)
      sec.append(el('p', {class: 'note'}, `${f.file}: ${f.rows} compared cells, ${f.matched} beside the cells below.`));
    sec.append(el('p', {class: 'note'}, 'Per cell, each run\'s median with its 95 % interval (order statistics; none below 6 samples). ' +
      'Where compare or duet results are given, their verdict and the interval of the ratio B/A stand beside run B.'));
    const runIds = [...new Set(M.cells.flatMap(c => c.runs.map(r => r.run)))].sort((a, b) => a - b);
    const tableBox = el('div', {class: 'scroll'}), charts = el('div', {class: 'charts small'});
    let det = null;
    function draw(cells) {
      const withCharts = !det || det.open;
      const head = el('tr', null, el('th', null, 'clip'), el('th', null, 'codec'),
        runIds.map(i => el('th', {'data-run': i}, `${D.runs[i].name}`, el('br'), el('small', null, `${D.runs[i].cpu} · ${D.runs[i].commit_label}`))));
      const tb = el('tbody');
      const frag = document.createDocumentFragment();
      for (const c of cells) {
        const tr = el('tr', null, el('td', null, c.motion ? `${c.motion} (${c.clip})` : c.clip), el('td', null, c.codec));
        for (const i of runIds) {
          const r = c.runs.find(x => x.run === i);
          const td = el('td', {class: 'num', 'data-run': i}, r ? intervalText(r, c.unit) : '–');
          for (const v of c.compare.filter(v => v.run_b === i)) {
            td.append(el('div', {class: 'verdict ' + v.verdict},
              `${v.verdict} ${v.ratio === null ? '' : '×' + fmt(v.ratio)}` + (v.lo !== null ? ` [${fmt(v.lo)}, ${fmt(v.hi)}]` : '') +
              ` vs ${v.run_a >= 0 ? D.runs[v.run_a].name : v.a}`));
          }
          tr.append(td);
        }
        const loose = c.compare.filter(v => !runIds.includes(v.run_b));
        if (loose.length) tr.append(el('td', {class: 'note'}, loose.map(v => `${v.a} → ${v.b}: ${v.verdict} ×${fmt(v.ratio)}`).join('; ')));
        tb.append(tr);
        if (!withCharts) continue;
        const pts = c.runs.map((r, k) => {
          const verdict = c.compare.find(v => v.run_b === r.run);
          return {x: runIds.indexOf(r.run), median: r.median, lo: r.lo, hi: r.hi, color: COLORS[k % COLORS.length],
                  mark: verdict ? verdict.verdict : null,
                  tip: [['run', D.runs[r.run].name], ['CPU', D.runs[r.run].cpu], ['commit', D.runs[r.run].commit_label],
                        ['median', intervalText(r, c.unit)], ['meter', r.meter]].concat(
                        verdict ? [['compare', `${verdict.verdict} ×${fmt(verdict.ratio)} [${fmt(verdict.lo)}, ${fmt(verdict.hi)}] (${verdict.basis}) ${verdict.note}`]] : [])};
        });
        const fig = el('figure', {class: 'cellchart', 'data-cell': `${c.folder}|${c.clip}|${c.codec}|${c.measure}`},
          intervalChart(pts, {labels: runIds.map(i => D.runs[i].name), ylabel: c.unit, rotate: runIds.length > 3}),
          el('figcaption', null, `${c.clip} ${c.codec}`));
        frag.append(fig);
      }
      tableBox.replaceChildren(el('table', {class: 'data cells'}, el('thead', null, head), tb));
      charts.replaceChildren(frag);
    }
    const ctl = filterControls(M.cells, draw, 'machines');
    // With many runs the charts wait for a click, so the page opens quickly; the table is always there.
    det = el('details', {class: 'machine-charts'}, el('summary', null, 'One chart per decode cell'), charts);
    det.open = runIds.length <= 6;
    det.addEventListener('toggle', () => { if (det.open) draw(ctl.get()); });
    sec.append(ctl.box, tableBox, det);
    draw(ctl.get());
  }

  // ---- section: commits ----------------------------------------------------------------------
  function sectionCommits(sec) {
    const method = D.change_point_method;
    sec.append(el('p', {class: 'note'}, `Commit order: ${D.commit_order.source}. Change points: ${method.name}; ` +
      `alpha = ${method.alpha}, ${method.permutations} permutations, significant at p ≤ ${method.max_p}; ` +
      `a significant change of less than ${method.min_magnitude * 100} % between the medians either side is listed as below the floor. ` +
      `Each commit's samples (on a log scale, at most ${method.max_samples_per_group} at evenly spaced quantiles) are the points; a change falls between commits.`));
    let any = false, anyOpen = false;
    for (const g of D.commits) {
      const box = el('div', {class: 'cpu-group', 'data-cpu': g.cpu});
      box.append(el('h3', null, `${g.cpu}: ${g.commits.length} commit${g.commits.length === 1 ? '' : 's'}`));
      box.append(el('ol', {class: 'commits'}, g.commits.map(c => el('li', {'data-commit': c.commit},
        el('code', null, c.label), ` (${c.runs.map(i => D.runs[i].name).join(', ')})`))));
      if (g.commits.length < 2) {
        box.append(el('p', {class: 'note'}, 'One commit on this CPU: no history to draw.'));
        sec.append(box);
        continue;
      }
      any = true;
      const strong = [], weak = [];
      for (const c of g.cells) for (const cp of c.change_points) (cp.below_floor ? weak : strong).push({c, cp});
      const cpItem = ({c, cp}) => el('li', {'data-commit': cp.commit, 'data-cell': `${c.folder}|${c.clip}|${c.codec}|${c.measure}`},
        `${c.folder} ${c.clip} ${c.codec} ${c.measure}: at `, el('code', null, short(cp.commit)), ` (after ${short(cp.after)}), ` +
        `median ${fmt(cp.median_before)} → ${fmt(cp.median_after)} ${c.unit} (×${fmt(cp.ratio)}), p = ${fmt(cp.p)}`);
      box.append(el('h4', null, `Change points: ${strong.length}`));
      box.append(strong.length ? el('ul', {class: 'change-points'}, strong.map(cpItem)) : el('p', {class: 'none'}, 'none found'));
      if (weak.length) {
        const det = el('details', null, el('summary', null, `${weak.length} significant but below the ${method.min_magnitude * 100} % floor`));
        det.append(el('ul', {class: 'below-floor'}, weak.map(cpItem)));
        box.append(det);
      }
      const charts = el('div', {class: 'charts small'});
      const labels = g.commits.map(c => c.label.slice(0, 8));
      const draw = cells => {
        const frag = document.createDocumentFragment();
        for (const c of cells) {
          const pts = c.points.map(p => ({x: p.c, median: p.median, lo: p.lo, hi: p.hi, n: p.n,
            tip: [['commit', g.commits[p.c].commit], ['runs', p.runs], ['median', intervalText(p, c.unit)],
                  ['range', `${fmt(p.min)} – ${fmt(p.max)}`]]}));
          const marks = c.change_points.map(cp => ({x: cp.c, label: `${short(cp.commit).slice(0, 8)} ×${fmt(cp.ratio, 3)}`, weak: cp.below_floor}));
          frag.append(el('figure', {class: 'cellchart', 'data-cell': `${c.folder}|${c.clip}|${c.codec}|${c.measure}`},
            intervalChart(pts, {labels, marks, line: true, ylabel: c.unit, rotate: true}),
            el('figcaption', null, `${c.clip} ${c.codec}`)));
        }
        charts.replaceChildren(frag);
      };
      const ctl = filterControls(g.cells, draw, 'commits-' + D.commits.indexOf(g));
      // The first CPU's charts at once; the others when opened (a page of many runs opens quickly).
      const det = el('details', {class: 'commit-charts'}, el('summary', null, 'decode cost per cell, commit by commit'), ctl.box, charts);
      let drawn = false;
      det.addEventListener('toggle', () => { if (det.open && !drawn) { drawn = true; draw(ctl.get()); } });
      box.append(det);
      if (!anyOpen) { anyOpen = true; det.open = true; drawn = true; draw(ctl.get()); }
      sec.append(box);
    }
    const P = D.profiles;
    if (P.series.length) {
      any = true;
      const box = el('div', {class: 'profiles'});
      box.append(el('h3', null, 'Callgrind instructions per decoded frame (profile.csv)'));
      box.append(el('p', {class: 'note'}, P.files.map(f => `${short(f.commit)}: ${f.file}`).join('; ')));
      const head = el('tr', null, el('th', null, 'clip'), el('th', null, 'codec'), P.commits.map(c => el('th', null, el('code', null, c.label.slice(0, 8)))));
      const tb = el('tbody', null, P.series.map(s => el('tr', null, el('td', null, s.clip), el('td', null, s.codec),
        s.values.map(v => el('td', {class: 'num'}, v === null ? '–' : fmt(v, 6))))));
      box.append(el('div', {class: 'scroll'}, el('table', {class: 'data profile'}, el('thead', null, head), tb)));
      const charts = el('div', {class: 'charts small'});
      for (const s of P.series) {
        const pts = s.values.map((v, k) => ({x: k, median: v, tip: [['commit', P.commits[k].commit], ['instructions per frame', fmt(v, 6)], ['source', s.source || '']]}));
        charts.append(el('figure', {class: 'cellchart'}, intervalChart(pts, {labels: P.commits.map(c => c.label.slice(0, 8)), line: true, ylabel: 'instructions', rotate: true}),
          el('figcaption', null, `${s.clip} ${s.codec}`)));
      }
      box.append(charts);
      sec.append(box);
    }
    if (!any && !D.commits.length) sec.append(el('p', null, 'No `tables` run given.'));
  }

  // ---- section: provenance -------------------------------------------------------------------
  function sectionProvenance(sec) {
    const gen = D.generator;
    sec.append(el('p', {class: 'note'}, `Made by bapbench ${gen.version} (commit ${gen.commit}): ${gen.command}`));
    const tb = el('tbody'), views = [];
    for (const r of D.runs) {
      const pre = el('pre', {class: 'machine-json', 'data-run': r.id, hidden: ''});
      const btn = el('button', {class: 'machine-json', 'data-run': r.id, type: 'button', onclick: () => {
        if (!pre.textContent) pre.textContent = `${r.dir}/machine.json\n` + JSON.stringify(r.machine, null, 2);
        pre.hidden = !pre.hidden;
      }}, 'machine.json');
      const opts = r.machine.options ? Object.entries(r.machine.options).filter(([, v]) => !(v && typeof v === 'object' && v.given === false))
        .map(([k, v]) => `${k}=${v && typeof v === 'object' && 'value' in v ? v.value : JSON.stringify(v)}`).join(' ') : '';
      tb.append(el('tr', {'data-run': r.id}, el('td', null, r.name), el('td', null, r.kind), el('td', null, r.cpu),
        el('td', null, r.kernel), el('td', null, r.compiler), el('td', null, el('code', {title: r.commit}, r.commit_label)),
        el('td', null, r.date), el('td', {class: 'opts'}, opts), el('td', null, btn)));
      views.push(pre);
    }
    sec.append(el('div', {class: 'scroll'}, el('table', {class: 'data runs'},
      el('thead', null, el('tr', null, ['run', 'kind', 'CPU', 'kernel', 'compiler', 'commit', 'date', 'options given', ''].map(h => el('th', null, h)))), tb)));
    sec.append(...views);  // below the table, full width, whichever buttons are pressed
    sec.append(el('p', {class: 'note'}, 'Folders as given: ' + D.runs.map(r => r.dir).join(', ')));
  }

  // ---- the page ------------------------------------------------------------------------------
  const sections = [
    ['tables', 'Tables 1–3', sectionTables],
    ['frontier', 'The frontier', sectionFrontier],
    ['machines', 'Machines side by side', sectionMachines],
    ['commits', 'Commits', sectionCommits],
    ['provenance', 'Provenance', sectionProvenance]];
  const header = el('header', null, el('h1', null, 'bapbench report'),
    el('p', null, `${D.runs.length} run${D.runs.length === 1 ? '' : 's'}, ` +
      `${new Set(D.runs.map(r => r.cpu_key)).size} CPU type(s), ${D.commit_order.commits.length} commit(s)`),
    el('nav', null, sections.map(([id, title]) => el('a', {href: '#' + id}, title))));
  document.body.append(header);
  for (const [id, title, fn] of sections) {
    const sec = el('section', {id}, el('h2', null, title));
    document.body.append(sec);
    try {
      fn(sec);
      performance.mark('bap-drawn-' + id);  // per section: what a slow page spends its time on
    } catch (e) {
      sec.append(el('p', {class: 'error'}, `This section failed to draw: ${e}`));
      console.error(e);
    }
  }
  document.documentElement.dataset.ready = '1';
  performance.mark('bap-ready');
})();
