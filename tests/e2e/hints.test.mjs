// End to end in headless Chromium: the look-ahead hints (issue 20). The real
// server, the real page: the Hints switch starts the worker, the page shows
// its progress, the picture colours the blocks by risk, the hover tip gives
// a block's prediction as the server has it, and a turn takes the hints away
// until the tower rests again.
//   node --test tests/e2e/hints.test.mjs   (JENGA_BIN=path/to/jenga;
//   JENGA_HINTS_SCREENSHOT=file.png also keeps a picture of the page)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, startServer, pixelsOf } from './serve.mjs';

const HINTS_TIMEOUT_MS = 240000;  // a bound on the wait (other tests share the CPU)

let server, base, browser, sessions;

before(async () => {
  sessions = mkdtempSync(join(tmpdir(), 'jenga-e2e-hints-'));
  // the forks at normal priority: other tests run beside this one
  ({ server, base } = await startServer(['--levels', '7', '--seed', '4417', '--sessions', sessions,
    '--hint-priority', 'normal']));
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
});

after(async () => {
  await browser?.close();
  server?.kill('SIGTERM');
  rmSync(sessions, { recursive: true, force: true });
});

const getJson = async (path) => (await fetch(base + path)).json();

// pixels of the picture in the hints' colours: green (clean) and amber (tight or risky)
const huedPixels = (page) => page.evaluate(() => {
  const v = document.getElementById('view');
  const c = document.createElement('canvas');
  c.width = v.naturalWidth; c.height = v.naturalHeight;
  const g = c.getContext('2d');
  g.drawImage(v, 0, 0);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let green = 0, amber = 0;
  for (let i = 0; i < d.length; i += 4) {
    const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
    if (gr > r + 25 && gr > b + 40) green++;
    if (r > 200 && gr > 110 && gr < 190 && b < 90) amber++;
  }
  return { green, amber };
});

test('the hints switch colours the picture, the tip tells the prediction, a turn takes them away', async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(base + '/');
  await page.waitForFunction(() => {
    const v = document.getElementById('view');
    return v.naturalWidth > 0 && v.dataset.viewer;
  }, null, { timeout: 20000 });
  // off by default
  assert.equal(await page.isChecked('#hints-on'), false);
  await page.waitForFunction(() => document.getElementById('hints-progress').textContent.startsWith('Off'));
  const before = await huedPixels(page);

  await page.click('#hints-on');
  await page.waitForFunction(() => document.getElementById('hints-progress').textContent.startsWith('Hints:') ||
    document.getElementById('hints-progress').textContent.startsWith('Ready'), null, { timeout: HINTS_TIMEOUT_MS });
  await page.waitForFunction(() => document.getElementById('hints-progress').textContent.startsWith('Ready'), null,
    { timeout: HINTS_TIMEOUT_MS });
  const hints = await getJson('/api/hints');
  assert.equal(hints.status, 'ready');
  assert.ok(hints.total > 5, `only ${hints.total} hints`);
  const state = await getJson('/api/state');
  assert.equal(hints.rest_key, state.rest_key, 'the hints are of another tower than the one shown');
  // the legend counts what the server says
  const counts = { clean: 0, amber: 0 };
  for (const h of hints.hints) {
    if (h.prediction === 'clean') counts.clean++;
    if (h.prediction === 'tight' || h.prediction === 'risky') counts.amber++;
  }
  await page.waitForFunction((n) => document.getElementById('hints-clean').textContent === String(n), counts.clean);
  assert.equal(await page.textContent('#hints-amber'), String(counts.amber));

  // the picture: blocks in the hints' colours now, where there were none
  await page.waitForTimeout(800);
  const after = await huedPixels(page);
  if (counts.clean > 0) assert.ok(after.green > before.green + 150, `green pixels ${before.green} -> ${after.green}`);
  if (counts.amber > 0) assert.ok(after.amber > before.amber + 150, `amber pixels ${before.amber} -> ${after.amber}`);
  if (process.env.JENGA_HINTS_SCREENSHOT) await page.screenshot({ path: process.env.JENGA_HINTS_SCREENSHOT });

  // the tip over a block gives its prediction as the server has it
  const pic = await page.evaluate(() => {
    const v = document.getElementById('view');
    return { viewer: v.dataset.viewer, width: v.naturalWidth, height: v.naturalHeight };
  });
  const target = hints.hints.find((h) => h.level >= 2) || hints.hints[0];
  const px = await pixelsOf(base, target.block, pic);
  assert.ok(px.length > 0, `block ${target.block} is not in the picture`);
  const [x, y] = px[Math.floor(px.length / 2)];
  const box = await page.locator('#view').boundingBox();
  const s = Math.max(box.width / pic.width, box.height / pic.height);
  const sx = box.x + (box.width - pic.width * s) / 2 + x * s, sy = box.y + (box.height - pic.height * s) / 2 + y * s;
  await page.mouse.move(sx - 3, sy);
  await page.mouse.move(sx, sy);
  await page.waitForFunction(() => !document.getElementById('tip').hidden &&
    document.getElementById('tip').textContent.includes('hint:'), null, { timeout: 10000 });
  const tip = await page.textContent('#tip');
  assert.ok(tip.includes(`Block ${target.block}`), tip);
  const words = { clean: 'clean', tight: 'tight', risky: 'risky', falls: 'fall', failed: 'could not' }[target.prediction];
  assert.ok(tip.includes(words), `the tip "${tip}" does not say ${target.prediction}`);

  // a turn: the hints go until the tower rests again, and come back for the new tower
  const r = await fetch(base + '/api/select', { method: 'POST', body: JSON.stringify({ block: target.block }) });
  assert.equal(r.status, 202);
  await page.waitForFunction(() => document.getElementById('hints-progress').textContent.startsWith('Waiting'), null,
    { timeout: 10000 });
  assert.equal((await getJson('/api/hints')).hints.length, 0);
  await page.close();
});
