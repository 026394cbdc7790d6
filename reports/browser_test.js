#!/usr/bin/env node
// Opens an adaptbench page (index.html) from file:// in headless Chromium and checks that it
// works offline: every chart drawn (an SVG with data marks and labelled axes), the expected number of charts, no
// console errors, no page errors and no request beyond file://; at 1280 px no table is wider
// than its column, every line chart with more than one coloured series has a legend, every
// link in a table resolves (an id in the page, or a file next to it), a report page (one with a
// summary) opens with its headline, and the Methods compared tables show every method with the
// values of summary.csv, ranked. Saves a full-page screenshot.
//
//   node reports/browser_test.js PAGE.html EXPECTED_CHARTS|@FILE SCREENSHOT.png
//
// Environment: ADB_CHROMIUM (default /usr/bin/chromium). Exit 0 when every check passes, 1 when
// one fails (each failure printed), 2 on bad arguments.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const {chromium} = require('playwright-core');

async function main() {
  const [page_path, expected_arg, shot] = process.argv.slice(2);
  // the expected count, or @FILE: a file holding it (written by a test that derived it)
  const expected = Number(expected_arg && expected_arg.startsWith('@')
      ? fs.readFileSync(expected_arg.slice(1), 'utf8').trim() : expected_arg);
  if (!page_path || !shot || !Number.isInteger(expected) || expected < 0) {
    console.error('usage: browser_test.js PAGE.html EXPECTED_CHARTS SCREENSHOT.png');
    return 2;
  }
  if (!fs.existsSync(page_path)) {
    console.error(`browser_test: ${page_path}: no such file`);
    return 2;
  }
  const url = 'file://' + path.resolve(page_path);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'adb-chromium-'));
  const failures = [];
  let context;
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath: process.env.ADB_CHROMIUM || '/usr/bin/chromium',
      headless: true,
      args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--disable-background-networking',
             '--disable-component-update', '--disable-sync', '--no-first-run'],
      viewport: {width: 1280, height: 900},
    });
    const page = await context.newPage();
    page.on('console', (msg) => {
      if (msg.type() === 'error') failures.push(`console error: ${msg.text()}`);
    });
    page.on('pageerror', (err) => failures.push(`page error: ${err.message}`));
    page.on('request', (req) => {
      if (!req.url().startsWith('file://') && !req.url().startsWith('data:') &&
          !req.url().startsWith('blob:')) {
        failures.push(`network request: ${req.url()}`);
      }
    });
    page.on('requestfailed', (req) => failures.push(`failed to load: ${req.url()}`));
    await page.goto(url, {waitUntil: 'load', timeout: 30000});
    await page.waitForFunction(() => window.adbReport !== undefined, null, {timeout: 30000});
    await page.evaluate(() => window.adbReport.done);
    const result = await page.evaluate(() => {
      const charts = Array.from(document.querySelectorAll('[data-chart]'));
      return {
        state: {total: window.adbReport.total, rendered: window.adbReport.rendered,
                failed: window.adbReport.failed, errors: window.adbReport.errors},
        charts: charts.map((el) => ({
          id: el.dataset.chart,
          rendered: el.dataset.rendered === 'true',
          svg: el.querySelectorAll('svg').length,
          marks: el.querySelectorAll('svg g.role-mark > *').length,
          // axes drawn without a single label: a scale whose domain broke (a zero on a log axis)
          blankAxes: Array.from(el.querySelectorAll('svg g.role-axis')).filter((a) =>
            a.querySelector('g.role-axis-domain') !== null &&
            a.querySelectorAll('g.role-axis-label text').length === 0).length,
        })),
        images: Array.from(document.images).map((img) => ({
          src: img.getAttribute('src'), ok: img.complete && img.naturalWidth > 0})),
        // tables wider than their column (the wrapper scrolls)
        overflowing: Array.from(document.querySelectorAll('.table-wrap'))
            .filter((w) => w.scrollWidth > w.clientWidth + 1)
            .map((w) => {
              const s = w.closest('section');
              return `${s ? s.id : '?'}: table ${w.scrollWidth} px in ${w.clientWidth} px`;
            }),
        pageWidth: document.documentElement.scrollWidth,
        // line charts: the distinct stroke colours of their lines, and whether a legend is drawn
        lines: charts.map((el) => {
          const strokes = new Set();
          el.querySelectorAll('svg g.mark-line path').forEach((p) => {
            const c = p.getAttribute('stroke');
            if (c && c !== 'none') strokes.add(c);
          });
          return {id: el.dataset.chart, colours: strokes.size,
                  legend: el.querySelectorAll('svg g.role-legend').length > 0,
                  title: (el.querySelector('svg g.role-title text') || {}).textContent || ''};
        }),
        links: Array.from(document.querySelectorAll('table a[href]')).map((a) => a.getAttribute('href')),
        ids: Array.from(document.querySelectorAll('[id]')).map((e) => e.id),
        summary: document.getElementById('summary') !== null,
        // Methods compared: each ranked table's rows as drawn
        compared: Array.from(document.querySelectorAll('table.compared')).map((t) => ({
          rows: Array.from(t.querySelectorAll('tbody tr')).map((r) => ({
            robot: r.dataset.robot, method: r.dataset.method, load: r.dataset.load,
            noise: r.dataset.noise, bound: r.dataset.bound !== undefined,
            boundKind: r.dataset.bound || '',
            lost: Number(r.dataset.lost || 0),
            notApplicable: r.dataset.notApplicable === 'true',
            shown: r.getBoundingClientRect().height > 0,
            rank: r.cells.length > 0 ? r.cells[0].textContent.trim() : '',
            values: Array.from(r.querySelectorAll('td[data-metric]')).map((c) => ({
              metric: c.dataset.metric, mean: Number(c.dataset.mean),
              text: c.textContent.trim()})),
          })),
        })),
        headline: (() => {
          const h = document.getElementById('headline');
          const first = document.querySelector('main section');
          return {present: h !== null, first: first !== null && first.id === 'headline',
                  rows: h ? h.querySelectorAll('table tbody tr').length : 0,
                  best: h ? Array.from(h.querySelectorAll('table tbody tr[data-best]')).map((r) => ({
                    robot: r.dataset.robot, method: r.dataset.best})) : []};
        })(),
        // the aggregates across loads: the methods they rank
        aggregate: Array.from(document.querySelectorAll('table.aggregate tbody tr')).map((r) => ({
          robot: r.dataset.robot, method: r.dataset.method})),
      };
    });
    if (result.charts.length !== expected) {
      failures.push(`expected ${expected} charts, the page has ${result.charts.length}`);
    }
    if (result.state.total !== result.charts.length) {
      failures.push(`${result.state.total} specifications for ${result.charts.length} placeholders`);
    }
    for (const e of result.state.errors) failures.push(e);
    for (const c of result.charts) {
      if (!c.rendered || c.svg === 0 || c.marks === 0) {
        failures.push(`chart ${c.id} not drawn (rendered ${c.rendered}, svg ${c.svg}, marks ${c.marks})`);
      }
      if (c.blankAxes > 0) failures.push(`chart ${c.id}: ${c.blankAxes} axes without a label`);
    }
    for (const img of result.images) {
      if (!img.ok) failures.push(`image not loaded: ${img.src}`);
    }
    for (const o of result.overflowing) failures.push(`table overflows at 1280 px: ${o}`);
    if (result.pageWidth > 1280) failures.push(`the page is ${result.pageWidth} px wide at 1280 px`);
    for (const l of result.lines) {
      if (l.colours > 1 && !l.legend) {
        failures.push(`chart ${l.id} (${l.title}): ${l.colours} coloured lines and no legend`);
      }
    }
    const ids = new Set(result.ids);
    const pageDir = path.dirname(path.resolve(page_path));
    let resolved = 0;
    for (const href of new Set(result.links)) {
      if (href.startsWith('#')) {
        if (!ids.has(decodeURIComponent(href.slice(1)))) failures.push(`link ${href}: no such id`);
      } else if (!/^[a-z]+:/.test(href)) {
        const file = path.resolve(pageDir, decodeURIComponent(href.split('#')[0]));
        if (!fs.existsSync(file)) failures.push(`link ${href}: no such file`);
      }
      ++resolved;
    }
    if (result.summary) {
      if (!result.headline.present || !result.headline.first || result.headline.rows === 0) {
        failures.push(`headline: present ${result.headline.present}, first section ` +
                      `${result.headline.first}, ${result.headline.rows} rows`);
      }
    }
    checkCompared(result, path.join(pageDir, 'summary.csv'), failures);
    fs.mkdirSync(path.dirname(path.resolve(shot)), {recursive: true});
    await page.screenshot({path: shot, fullPage: true});
    const marks = result.charts.reduce((s, c) => s + c.marks, 0);
    console.log(`${page_path}: ${result.charts.length} charts drawn (${marks} marks), ` +
                `${result.images.length} images, ${resolved} table links, screenshot ${shot}`);
  } finally {
    if (context) await context.close();
    fs.rmSync(profile, {recursive: true, force: true});
  }
  for (const f of failures) console.error(`FAIL: ${f}`);
  return failures.length ? 1 : 0;
}

// The fields of one CSV line (RFC 4180: a quoted field may hold commas and doubled quotes).
function csvFields(line) {
  const out = [];
  let cur = '', quoted = false;
  for (let i = 0; i < line.length; ++i) {
    const c = line[i];
    if (quoted) {
      if (c === '"' && line[i + 1] === '"') {
        cur += '"';
        ++i;
      } else if (c === '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c === '"') {
      quoted = true;
    } else if (c === ',') {
      out.push(cur);
      cur = '';
    } else {
      cur += c;
    }
  }
  out.push(cur);
  return out;
}

// The Methods compared tables against summary.csv (written from summary.json beside the page):
// every method of the robot and load present (or marked not applicable), every value shown equal
// to the summary's mean, the learned methods ranked 1, 2, ... by the first metric; the bounds
// (summary.csv's bound column, decided from the cells' costs) drawn as bounds, never ranked, never
// the headline's best learned method, never in the aggregates across loads.
function checkCompared(result, csvFile, failures) {
  const tables = result.compared;
  if (tables.length === 0) return;
  if (!fs.existsSync(csvFile)) {
    failures.push(`methods compared: ${csvFile}: no such file`);
    return;
  }
  const lines = fs.readFileSync(csvFile, 'utf8').trim().split(/\r?\n/);
  const header = lines[0].split(',');
  const col = (name) => header.indexOf(name);
  const mean = new Map();
  const bound = new Map();  // method -> its bound kind ('' when learned)
  const methods = new Map();  // robot,load -> methods with a group
  for (const line of lines.slice(1)) {
    const f = csvFields(line);
    const [robot, method, load, noise, metric] =
        ['robot', 'method', 'load', 'noise', 'metric'].map((k) => f[col(k)]);
    mean.set([robot, method, load, noise, metric].join('\u0000'), Number(f[col('mean')]));
    if (col('bound') < 0) {
      failures.push(`${csvFile}: no bound column`);
      return;
    }
    bound.set(method, f[col('bound')] || '');
    const key = robot + '\u0000' + load;
    if (!methods.has(key)) methods.set(key, new Set());
    methods.get(key).add(method);
  }
  for (const t of tables) {
    if (t.rows.length === 0) continue;
    const {robot, load} = t.rows[0];
    const where = `methods compared ${robot}, ${load}`;
    const shown = new Set(t.rows.filter((r) => r.shown).map((r) => r.method));
    for (const m of methods.get(robot + '\u0000' + load) || []) {
      if (!shown.has(m)) failures.push(`${where}: method ${m} has a summary group and no row`);
    }
    // the ranking metric: the first value column (tracking or task-space error)
    const ranked = t.rows.find((r) => !r.notApplicable && r.values.length > 0);
    const by = ranked ? ranked.values[0].metric : undefined;
    // methods that lost seeds (diverged, failed) rank after all that finished every seed
    let rank = 0, last = -Infinity, lostSeen = false;
    for (const r of t.rows) {
      if (r.notApplicable) continue;
      for (const v of r.values) {
        const want = mean.get([robot, r.method, load, r.noise, v.metric].join('\u0000'));
        if (want === undefined || Math.abs(v.mean - want) > 1e-12 * Math.max(1, Math.abs(want))) {
          failures.push(`${where}: ${r.method} ${v.metric} ${v.mean}, summary ${want}`);
        }
        if (v.text === '') failures.push(`${where}: ${r.method} ${v.metric} shows nothing`);
      }
      const kind = bound.get(r.method) || '';
      if (r.boundKind !== kind) {
        failures.push(`${where}: ${r.method} drawn as bound '${r.boundKind}', summary.csv '${kind}'`);
      }
      if (r.bound || kind !== '') {
        if (r.rank !== 'bound') failures.push(`${where}: bound ${r.method} ranked '${r.rank}'`);
        continue;
      }
      if (r.rank !== String(++rank)) failures.push(`${where}: ${r.method} rank '${r.rank}', expected ${rank}`);
      if (r.lost > 0 && !lostSeen) {
        lostSeen = true;
        last = -Infinity;
      } else if (r.lost === 0 && lostSeen) {
        failures.push(`${where}: ${r.method} finished every seed and ranks after one that did not`);
      }
      const v = r.values.find((x) => x.metric === by);
      if (v === undefined) {
        last = Infinity;  // no value: ranked last
      } else {
        if (v.mean < last) failures.push(`${where}: ${r.method} ranked after a worse method`);
        last = v.mean;
      }
    }
  }
  for (const b of result.headline.best) {
    if (bound.get(b.method)) failures.push(`headline ${b.robot}: best learned method ${b.method} is a bound`);
  }
  for (const a of result.aggregate) {
    if (bound.get(a.method)) failures.push(`aggregates ${a.robot}: bound ${a.method} ranked among the learned`);
  }
}

main().then((code) => process.exit(code), (err) => {
  console.error(`browser_test: ${err.stack || err}`);
  process.exit(1);
});
