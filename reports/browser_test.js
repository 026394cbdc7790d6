#!/usr/bin/env node
// Opens an adaptbench page (index.html) from file:// in headless Chromium and checks that it
// works offline: every chart drawn (an SVG with data marks), the expected number of charts, no
// console errors, no page errors and no request beyond file://. Saves a full-page screenshot.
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
      viewport: {width: 1360, height: 900},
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
        })),
        images: Array.from(document.images).map((img) => ({
          src: img.getAttribute('src'), ok: img.complete && img.naturalWidth > 0})),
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
    }
    for (const img of result.images) {
      if (!img.ok) failures.push(`image not loaded: ${img.src}`);
    }
    fs.mkdirSync(path.dirname(path.resolve(shot)), {recursive: true});
    await page.screenshot({path: shot, fullPage: true});
    const marks = result.charts.reduce((s, c) => s + c.marks, 0);
    console.log(`${page_path}: ${result.charts.length} charts drawn (${marks} marks), ` +
                `${result.images.length} images, screenshot ${shot}`);
  } finally {
    if (context) await context.close();
    fs.rmSync(profile, {recursive: true, force: true});
  }
  for (const f of failures) console.error(`FAIL: ${f}`);
  return failures.length ? 1 : 0;
}

main().then((code) => process.exit(code), (err) => {
  console.error(`browser_test: ${err.stack || err}`);
  process.exit(1);
});
