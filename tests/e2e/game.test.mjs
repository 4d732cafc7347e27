// End to end in headless Chromium (Debian's), driven by playwright-core: the
// real server, the real page, real clicks on the picture.
//   node --test tests/e2e/game.test.mjs   (JENGA_BIN=path/to/jenga)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const BIN = process.env.JENGA_BIN || 'build/jenga';
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
// a turn is ~25 s simulated, paced to the wall clock
const TURN_TIMEOUT_MS = 150000;

let server, base, browser, sessions;

before(async () => {
  sessions = mkdtempSync(join(tmpdir(), 'jenga-e2e-'));
  server = spawn(BIN, ['serve', '--port', '0', '--levels', '8', '--seed', '3', '--sessions', sessions],
    { stdio: ['ignore', 'pipe', 'inherit'] });
  base = await new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving on (http:\/\/[0-9.]+:\d+)/);
      if (m) resolve(m[1]);
    });
    server.on('exit', (code) => reject(new Error(`jenga serve exited with ${code}`)));
  });
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
});

after(async () => {
  await browser?.close();
  server?.kill('SIGTERM');
  rmSync(sessions, { recursive: true, force: true });
});

const getJson = async (path) => (await fetch(base + path)).json();

// the page's viewer id and the size of its picture (the server's, asked at
// the size of the element it fills: not the default stream's)
const pictureOf = (page) => page.evaluate(() => {
  const v = document.getElementById('view');
  return { viewer: v.dataset.viewer, width: v.naturalWidth, height: v.naturalHeight };
});
async function openGame() {
  const page = await browser.newPage({ viewport: { width: 1280, height: 760 } });
  await page.goto(base + '/');
  await page.waitForFunction(() => {
    const v = document.getElementById('view');
    return v.naturalWidth > 0 && v.dataset.viewer && v.src.includes(`viewer=${v.dataset.viewer}`);
  }, null, { timeout: 20000 });
  return page;
}

// pixels of the page's picture where `id` is seen, found through /api/pick
// with the page's viewer on a grid over the middle third of the view (where
// the default camera puts the tower), a few requests in flight at a time
async function pixelsOf(id, pic) {
  const points = [];
  for (let y = 2; y < pic.height; y += 6)
    for (let x = Math.floor(pic.width / 3); x < (2 * pic.width) / 3; x += 6) points.push([x, y]);
  const hits = [];
  const IN_FLIGHT = 6;
  for (let i = 0; i < points.length; i += IN_FLIGHT) {
    const batch = points.slice(i, i + IN_FLIGHT);
    const picks = await Promise.all(batch.map(([x, y]) => getJson(`/api/pick?x=${x}&y=${y}&viewer=${pic.viewer}`)));
    picks.forEach((p, k) => { if (p.block === id) hits.push(batch[k]); });
  }
  return hits;
}

// a click on a pixel of the picture, which covers its element (centred)
async function clickStreamPixel(page, [x, y], pic) {
  const box = await page.locator('#view').boundingBox();
  const s = Math.max(box.width / pic.width, box.height / pic.height);
  await page.mouse.click(box.x + (box.width - pic.width * s) / 2 + x * s, box.y + (box.height - pic.height * s) / 2 + y * s);
}

test('the page shows a live stream of the tower', async () => {
  const page = await openGame();
  const first = await page.locator('#view').screenshot();
  // the picture changes as the simulation runs and the camera turns
  await fetch(base + '/api/camera', { method: 'POST', body: JSON.stringify({ azimuth: -0.6 }) });
  await page.waitForTimeout(1500);
  const second = await page.locator('#view').screenshot();
  assert.notDeepEqual(first, second, 'the stream image did not change');
  await page.close();
});

test('clicking an illegal block shows the refusal in words', async () => {
  const page = await openGame();
  const state = await getJson('/api/state');
  const pic = await pictureOf(page);
  const top = state.tower.find((b) => b.level === state.top_level && !b.legal);
  const px = await pixelsOf(top.id, pic);
  assert.ok(px.length > 0, `block ${top.id} of the top level is not visible`);
  await clickStreamPixel(page, px[Math.floor(px.length / 2)], pic);
  await page.waitForSelector('.toast', { timeout: 5000 });
  const text = await page.locator('.toast').first().textContent();
  assert.match(text, /below the highest completed level/);
  await page.close();
});

test('clicking a legal block plays a turn: phases go by, the score changes', async () => {
  const page = await openGame();
  const state = await getJson('/api/state');
  assert.equal(state.score[0], 0);
  const pic = await pictureOf(page);
  const px = await pixelsOf(10, pic);  // level 3, the middle block
  assert.ok(px.length > 0, 'block 10 is not visible');
  const mid = px.reduce((a, p) => [a[0] + p[0] / px.length, a[1] + p[1] / px.length], [0, 0]);
  const hover = await getJson(`/api/pick?x=${mid[0]}&y=${mid[1]}&viewer=${pic.viewer}`);
  assert.equal(hover.block, 10);
  await clickStreamPixel(page, mid, pic);
  // the phases go by in the panel
  const seen = new Set();
  const deadline = Date.now() + TURN_TIMEOUT_MS;
  while (Date.now() < deadline) {
    seen.add(await page.locator('#pusher-phase').textContent());
    seen.add(await page.locator('#stacker-phase').textContent());
    if ((await page.locator('#log li').count()) > 0) break;
    await page.waitForTimeout(200);
  }
  assert.ok(seen.has('pushing'), `phases seen: ${[...seen].join(', ')}`);
  assert.ok([...seen].some((p) => ['pulling', 'carrying', 'placing'].includes(p)), `phases seen: ${[...seen].join(', ')}`);
  const entry = await page.locator('#log li').first().textContent();
  assert.match(entry, /Block 10 .*standing/, entry);
  await page.waitForFunction(() => document.getElementById('score').textContent.trim() === '1', null, { timeout: 5000 });
  // a reload draws the same turn log (from the state's history)
  await page.reload();
  await page.waitForFunction(() => document.querySelectorAll('#log li').length > 0, null, { timeout: 10000 });
  const again = await page.locator('#log li').first().textContent();
  assert.match(again, /Block 10 .*standing/, again);
  const shot = await page.screenshot({ path: join(sessions, 'after-turn.png') });
  assert.ok(shot.length > 10000);
  await page.close();
});

test('a block clicked during a turn is queued next', async () => {
  const page = await openGame();
  const state = await getJson('/api/state');
  const pic = await pictureOf(page);
  const centre = async (id) => {
    const px = await pixelsOf(id, pic);
    assert.ok(px.length > 0, `block ${id} is not visible`);
    return px.reduce((a, p) => [a[0] + p[0] / px.length, a[1] + p[1] / px.length], [0, 0]);
  };
  // levels 4 and 2, the middle blocks
  const first = await centre(13), second = await centre(7);
  await clickStreamPixel(page, first, pic);
  const deadline = Date.now() + 20000;
  let s = state;
  while (Date.now() < deadline && !s.turn) {
    await page.waitForTimeout(100);
    s = await getJson('/api/state');
  }
  assert.ok(s.turn, 'the first click did not start a turn');
  assert.equal(s.turn.block, 13);
  assert.equal(s.can_queue, true);
  // the second click, during the turn, queues block 7: the page says so
  await clickStreamPixel(page, second, pic);
  await page.waitForFunction(() => /next: block 7/.test(document.getElementById('whose').textContent), null,
    { timeout: 10000 });
  const toasts = await page.locator('.toast').allTextContents();
  assert.ok(toasts.some((t) => /Block 7 is next/.test(t)), toasts.join(' | '));
  const after = await getJson('/api/state');
  assert.equal(after.next.block, 7);
  assert.equal(after.can_queue, false);
  await page.close();
});
