// End to end (issue 8): the Sessions card's "Export video" in headless
// Chromium runs an export job on the real server and offers an MP4 that
// downloads from the link the page shows.
//   node --test tests/e2e/export.test.mjs   (JENGA_BIN=path/to/jenga)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { BIN, CHROMIUM_ARGS, startServer } from './serve.mjs';

// the export of a ~4 s session at 640x360 (a liveness bound, not a target)
const EXPORT_TIMEOUT_MS = 180000;

let server, base, browser, sessions;

before(async () => {
  sessions = mkdtempSync(join(tmpdir(), 'jenga-e2e-export-'));
  // a finished session to export and watch: two turns (block 28 is tight,
  // block 10 comes out and is placed: 16 s)
  execFileSync(BIN, ['play', '--levels', '18', '--seed', '1', '--blocks', '28,10', '--turns', '2',
    '--record', join(sessions, 'recorded.jsonl')], { stdio: 'ignore' });
  ({ server, base } = await startServer(['--levels', '8', '--seed', '3', '--sessions', sessions]));
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
});

after(async () => {
  await browser?.close();
  server?.kill('SIGTERM');
  rmSync(sessions, { recursive: true, force: true });
});

test('Export video on a recorded session shows progress and offers the MP4', async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  await page.goto(base + '/');
  const item = page.locator('#sessions li.session[data-id="recorded.jsonl"]');
  await item.waitFor({ timeout: 20000 });
  // the live game's own recording cannot be exported yet
  const live = (await (await fetch(base + '/api/state')).json()).session;
  assert.equal(await page.locator(`#sessions li.session[data-id="${live}"] button.export-button`).isDisabled(), true);

  await page.selectOption('#export-size', '640x360');
  await item.locator('button.export-button').click();
  await item.locator('.gauge, a.export-download').first().waitFor({ timeout: 20000 });
  const link = item.locator('a.export-download');
  await link.waitFor({ timeout: EXPORT_TIMEOUT_MS });
  const href = await link.getAttribute('href');
  assert.match(href, /^\/api\/exports\/[^/]+\/file$/);

  const res = await fetch(base + href);
  assert.equal(res.status, 200);
  assert.equal(res.headers.get('content-type'), 'video/mp4');
  const bytes = new Uint8Array(await res.arrayBuffer());
  assert.ok(bytes.length > 1000, `only ${bytes.length} bytes`);
  assert.equal(new TextDecoder().decode(bytes.slice(4, 8)), 'ftyp', 'not an MP4');
  // the job says what the page showed
  const job = await (await fetch(base + href.replace(/\/file$/, ''))).json();
  assert.equal(job.state, 'done');
  assert.equal(job.width, 640);
  assert.equal(job.bytes, bytes.length);
  await page.close();
});

test('Watch plays a recorded session in the picture: play, pause, seek, speed, back to live', async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  await page.goto(base + '/');
  const item = page.locator('#sessions li.session[data-id="recorded.jsonl"]');
  await item.waitFor({ timeout: 20000 });
  const view = page.locator('#view');
  await page.waitForFunction(() => document.getElementById('view').dataset.viewer, null, { timeout: 20000 });
  const id = await view.getAttribute('data-viewer');
  const status = async () => (await fetch(`${base}/api/playback?viewer=${encodeURIComponent(id)}`)).json();

  await item.locator('button.watch-button').click();
  const player = page.locator('#player');
  await player.waitFor({ state: 'visible', timeout: 10000 });
  assert.equal(await player.getAttribute('data-session'), 'recorded.jsonl');
  let s = await status();
  assert.equal(s.session, 'recorded.jsonl');
  assert.equal(s.playing, true);
  assert.ok(s.duration > 10, `duration ${s.duration}`);
  // the recorded turn is marked on the timeline
  assert.equal(await page.locator('#player .player-mark').count(), s.turns.length);
  assert.equal(s.turns.length, 2);

  // playing: the picture changes (the arms move in the recording)
  await page.waitForFunction(() => document.getElementById('view').naturalWidth > 0);
  const shot = async () => (await view.screenshot()).toString('base64');
  const a = await shot();
  await page.waitForTimeout(700);
  assert.notEqual(await shot(), a, 'the picture did not move while the recording played');

  // pause, then seek to 0.3 s: the clock stays there
  await page.locator('#player-play').click();
  await page.waitForFunction(() => document.getElementById('player-play').textContent === 'Play');
  s = await status();
  assert.equal(s.playing, false);
  await page.locator('#player-seek').evaluate((el) => { el.value = '0.3'; el.dispatchEvent(new Event('change')); });
  await page.waitForFunction(() => Math.abs(Number(document.getElementById('player-seek').value) - 0.3) < 1e-6);
  await page.waitForTimeout(300);
  s = await status();
  assert.ok(Math.abs(s.t - 0.3) < 0.02, `t ${s.t}`);
  // speed 4x, played on
  await page.selectOption('#player-speed', '4');
  await page.waitForFunction(() => true);
  await page.locator('#player-play').click();
  await page.waitForTimeout(300);
  s = await status();
  assert.equal(s.speed, 4);
  assert.ok(s.t > 1.0, `t ${s.t} after 0.3 s at 4x from 0.3 s`);

  // a click on the recording selects nothing in the live game
  const box = await view.boundingBox();
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await item.locator('.export-error').waitFor({ timeout: 5000 });
  assert.match(await item.locator('.export-error').textContent(), /watching a recording/);
  const live = await (await fetch(base + '/api/state')).json();
  assert.equal(live.turn ?? null, null);

  // back to live
  await page.locator('#player-live').click();
  await player.waitFor({ state: 'hidden', timeout: 5000 });
  s = await status();
  assert.equal(s.live, true);
  await page.close();
});
