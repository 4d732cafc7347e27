// End to end in headless Chromium (Debian's), driven by playwright-core: the
// real server, the real page, real clicks on the picture.
//   node --test tests/e2e/game.test.mjs   (JENGA_BIN=path/to/jenga)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, pixelsOf, startServer } from './serve.mjs';

// a turn is ~25 s simulated, paced to the wall clock
const TURN_TIMEOUT_MS = 150000;

let server, base, browser, sessions;

before(async () => {
  sessions = mkdtempSync(join(tmpdir(), 'jenga-e2e-'));
  ({ server, base } = await startServer(['--levels', '8', '--seed', '3', '--sessions', sessions]));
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
  const px = await pixelsOf(base, top.id, pic);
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
  const px = await pixelsOf(base, 10, pic);  // level 3, the middle block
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
    const px = await pixelsOf(base, id, pic);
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
