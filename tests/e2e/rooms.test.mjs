// End to end in headless Chromium (issue 18): rooms and per-viewer cameras.
// Two tabs of a room each turn their own picture; a click plays in its own
// room only; the lobby lists the rooms and opens new ones; on a phone-sized
// window the picture is on top, whole, and a tap plays.
//   node --test tests/e2e/rooms.test.mjs   (JENGA_BIN=path/to/jenga;
//   JENGA_ROOMS_SHOTS=dir also keeps screenshots of the pages)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, startServer } from './serve.mjs';

const SHOTS = process.env.JENGA_ROOMS_SHOTS || null;
const DESK = { width: 1280, height: 760 };
const PHONE = { width: 390, height: 844 };
// a picture's signature: its mean grey level on a coarse grid (0..255 each);
// JPEG noise of a still scene moves a cell by a level or two, an orbit of
// 1.6 rad by tens
const SIGNATURE_GRID = [32, 24];
const STILL_DIFFERENCE = 6;   // mean |difference| of a picture that did not turn, at most
const TURNED_DIFFERENCE = 12; // of one that did, at least
const STREAM_ROUNDING = 16;   // px: the server rounds a stream's size to this
const WAIT_MS = 20000;        // a bound on waits for pictures and answers, not a target

let server, base, browser, sessions;

// jenga serve on `port` (0: any free one); resolves to its base URL
async function serve(port) {
  const started = await startServer(['--levels', '8', '--seed', '3', '--sessions', sessions], port);
  server = started.server;
  return started.base;
}

before(async () => {
  sessions = mkdtempSync(join(tmpdir(), 'jenga-e2e-rooms-'));
  base = await serve(0);
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
});

after(async () => {
  await browser?.close();
  server?.kill('SIGTERM');
  rmSync(sessions, { recursive: true, force: true });
});

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const getJson = async (path) => (await fetch(base + path)).json();
const postJson = async (path, body) => {
  const res = await fetch(base + path, { method: 'POST', body: JSON.stringify(body) });
  return { status: res.status, body: await res.json() };
};
async function until(what, check, timeout = WAIT_MS) {
  const deadline = Date.now() + timeout;
  for (;;) {
    const v = await check();
    if (v) return v;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await sleep(100);
  }
}
async function newRoom(body) {
  const r = await postJson('/api/rooms', body);
  assert.equal(r.status, 201, JSON.stringify(r.body));
  return r.body.room;
}
const closeRoom = (id) => fetch(`${base}/api/rooms/${id}`, { method: 'DELETE' });

// a page of a room (path '/' or '/rooms/{id}/') once its own stream shows
async function openPage(path, options = { viewport: DESK }) {
  const page = await browser.newPage(options);
  await page.goto(base + path);
  await page.waitForFunction(() => {
    const v = document.getElementById('view');
    return v.naturalWidth > 0 && v.dataset.viewer && v.src.includes(`viewer=${v.dataset.viewer}`) &&
      document.getElementById('mode').textContent !== '—';  // and the panel has its first state
  }, null, { timeout: WAIT_MS });
  return page;
}
// the page's viewer id, and the size of its picture (the server's, not the box's)
const pictureOf = (page) => page.evaluate(() => {
  const v = document.getElementById('view');
  const r = v.getBoundingClientRect();
  return { viewer: v.dataset.viewer, width: v.naturalWidth, height: v.naturalHeight,
    box: { x: r.x, y: r.y, width: r.width, height: r.height } };
});
// the client point of a picture pixel: the picture covers its box, centred
function clientPoint(pic, [x, y]) {
  const { box } = pic;
  const s = Math.max(box.width / pic.width, box.height / pic.height);
  return [box.x + (box.width - pic.width * s) / 2 + x * s, box.y + (box.height - pic.height * s) / 2 + y * s];
}
const pick = (roomBase, viewer, [x, y]) => getJson(`${roomBase}api/pick?x=${x}&y=${y}&viewer=${viewer}`);

// the middle of where a block is seen in a viewer's picture, found through
// api/pick on a grid over the middle of the picture (where the default
// camera puts the tower), a few requests in flight at a time; `want` says
// which block (its pick answer) will do
async function blockPixel(roomBase, pic, want) {
  const STEP = 8, IN_FLIGHT = 8;
  const points = [];
  for (let y = Math.floor(pic.height * 0.2); y < pic.height * 0.85; y += STEP)
    for (let x = Math.floor(pic.width / 3); x < (2 * pic.width) / 3; x += STEP) points.push([x, y]);
  const hits = new Map();  // block -> pixels
  for (let i = 0; i < points.length; i += IN_FLIGHT) {
    const batch = points.slice(i, i + IN_FLIGHT);
    const picks = await Promise.all(batch.map((p) => pick(roomBase, pic.viewer, p)));
    picks.forEach((p, k) => {
      if (p.block === null || !want(p)) return;
      if (!hits.has(p.block)) hits.set(p.block, []);
      hits.get(p.block).push(batch[k]);
    });
  }
  // the block seen most, at the hit nearest the middle of its hits
  const [block, px] = [...hits.entries()].sort((a, b) => b[1].length - a[1].length)[0] ?? [];
  assert.ok(block !== undefined, 'no such block in the picture');
  const mid = px.reduce((a, p) => [a[0] + p[0] / px.length, a[1] + p[1] / px.length], [0, 0]);
  const at = px.reduce((a, p) => (Math.hypot(p[0] - mid[0], p[1] - mid[1]) < Math.hypot(a[0] - mid[0], a[1] - mid[1]) ? p : a));
  return { block, pixel: at };
}

// the picture's signature (see SIGNATURE_GRID), drawn from the <img> itself
const signature = (page) => page.evaluate(([w, h]) => {
  const c = Object.assign(document.createElement('canvas'), { width: w, height: h });
  const g = c.getContext('2d');
  g.drawImage(document.getElementById('view'), 0, 0, w, h);
  const d = g.getImageData(0, 0, w, h).data;
  const out = [];
  for (let i = 0; i < d.length; i += 4) out.push((d[i] + d[i + 1] + d[i + 2]) / 3);
  return out;
}, SIGNATURE_GRID);
const difference = (a, b) => a.reduce((s, v, i) => s + Math.abs(v - b[i]), 0) / a.length;
const viewerInfo = async (roomBase, id) => (await getJson(`${roomBase}api/viewers`)).viewers.find((v) => v.id === id);
const shot = (page, name) => (SHOTS ? page.screenshot({ path: join(SHOTS, `${name}.png`) }) : null);

test('two tabs of a room: a drag turns only the picture of the tab it is in', async () => {
  const tab1 = await openPage('/'), tab2 = await openPage('/');
  const [pic1, pic2] = [await pictureOf(tab1), await pictureOf(tab2)];
  assert.notEqual(pic1.viewer, pic2.viewer);
  // the picture fills its box: asked at the box's size, no bands
  for (const p of [pic1, pic2]) {
    assert.ok(Math.abs(p.width - p.box.width) <= STREAM_ROUNDING && Math.abs(p.height - p.box.height) <= STREAM_ROUNDING,
      `picture ${p.width}x${p.height} in a box of ${p.box.width}x${p.box.height}`);
  }
  const seen = await blockPixel('/', pic1, (p) => p.level !== null);
  const still1 = await signature(tab1), still2 = await signature(tab2);

  // tab 2 drags across its picture
  const [x, y] = clientPoint(pic2, [pic2.width / 2, pic2.height / 2]);
  await tab2.mouse.move(x, y);
  await tab2.mouse.down();
  for (let k = 1; k <= 10; ++k) await tab2.mouse.move(x + 20 * k, y + 3 * k);
  await tab2.mouse.up();
  const v2 = await until('tab 2 to have a camera of its own', async () => {
    const v = await viewerInfo('/', pic2.viewer);
    return v?.own_camera ? v : null;
  });
  const room = await getJson('/api/state');
  assert.ok(Math.abs(v2.camera.azimuth - room.camera.azimuth) > 1, `azimuth ${v2.camera.azimuth} vs the room's ${room.camera.azimuth}`);
  const v1 = await viewerInfo('/', pic1.viewer);
  assert.equal(v1.own_camera, false);
  assert.equal(v1.follows, null);
  // tab 1 sees the same: its pixel still shows the block, its picture is still
  assert.equal((await pick('/', pic1.viewer, seen.pixel)).block, seen.block);
  await until('tab 2\'s picture to turn', async () => difference(await signature(tab2), still2) >= TURNED_DIFFERENCE);
  const d1 = difference(await signature(tab1), still1);
  assert.ok(d1 <= STILL_DIFFERENCE, `tab 1's picture changed by ${d1.toFixed(1)}`);
  await shot(tab2, 'orbited-tab');

  // tab 1 follows tab 2 (a presenter): it sees what tab 2 sees
  await until('tab 2 in tab 1\'s Follow list', () =>
    tab1.evaluate((id) => [...document.querySelectorAll('#view-follow option')].some((o) => o.value === id), pic2.viewer));
  await tab1.selectOption('#view-follow', pic2.viewer);
  await until('tab 1 to follow tab 2', async () => (await viewerInfo('/', pic1.viewer))?.follows === pic2.viewer);
  let last = null;
  await until('tab 1\'s picture to be tab 2\'s', async () => {
    last = difference(await signature(tab1), await signature(tab2));
    return last <= STILL_DIFFERENCE;
  }).catch((e) => { throw new Error(`${e.message} (they differ by ${last?.toFixed(1)})`); });
  // Reset view: tab 2 sees the room's view again, and so does tab 1 through it
  await tab2.click('#view-reset');
  await until('tab 2 back on the room\'s view', async () => (await viewerInfo('/', pic2.viewer))?.own_camera === false);
  await until('tab 1\'s picture back to the room\'s', async () => difference(await signature(tab1), still1) <= STILL_DIFFERENCE);
  // a resized window asks a picture of the new size
  await tab1.setViewportSize({ width: 800, height: 600 });
  await until('tab 1\'s picture at its new size', async () => {
    const p = await pictureOf(tab1);
    return p.box.width < pic1.box.width * 0.9 && Math.abs(p.width - p.box.width) <= STREAM_ROUNDING &&
      Math.abs(p.height - p.box.height) <= STREAM_ROUNDING;
  });
  await tab1.close();
  await tab2.close();
});

test('a click on a block plays in the room of its page only', async () => {
  const other = await newRoom({ name: 'e2e other', levels: 6, seed: 2 });
  const pageA = await openPage('/'), pageB = await openPage(other.url);
  const [picA, picB] = [await pictureOf(pageA), await pictureOf(pageB)];
  const legal = (p) => p.legal === true && p.level !== null;
  const inA = await blockPixel('/', picA, legal), inB = await blockPixel(other.url, picB, legal);

  await pageA.mouse.click(...clientPoint(picA, inA.pixel));
  const a = await until('a turn in the main room', async () => (await getJson('/api/state')).turn);
  assert.equal(a.block, inA.block);
  assert.equal((await getJson(`${other.url}api/state`)).turn, null, 'the click in the main room started a turn in the other');

  await pageB.mouse.click(...clientPoint(picB, inB.pixel));
  const b = await until('a turn in the other room', async () => (await getJson(`${other.url}api/state`)).turn);
  assert.equal(b.block, inB.block);
  const main = await getJson('/api/state');
  assert.ok(main.turn === null || main.turn.block === inA.block, `the main room's turn is on block ${main.turn?.block}`);
  assert.ok(main.next === null || main.next === undefined, 'the click in the other room queued a block in the main room');
  await pageA.close();
  await pageB.close();
  await closeRoom(other.id);
});

test('the lobby lists the rooms and opens a new one', async () => {
  const page = await openPage('/');
  const rooms = (await getJson('/api/rooms')).rooms;
  await page.waitForFunction((n) => document.querySelectorAll('#rooms li.room').length === n, rooms.length, { timeout: WAIT_MS });
  assert.equal(await page.locator('#rooms li.room.here').getAttribute('data-id'), 'main');
  assert.equal(await page.locator('#rooms li.here a').getAttribute('aria-current'), 'page');
  assert.equal(await page.inputValue('#room-link'), `${base}/`);

  await page.click('#new-room-box summary');
  await page.fill('#new-room input[name=name]', 'E2E lobby');
  await page.selectOption('#new-room select[name=mode]', 'two-player');
  await page.fill('#new-room input[name=levels]', '6');
  await page.fill('#new-room input[name=seed]', '4');
  await page.click('#new-room button[type=submit]');
  await page.waitForURL(/\/rooms\/[a-z0-9-]+\/$/, { timeout: WAIT_MS });
  const id = new URL(page.url()).pathname.split('/')[2];
  // the new room's page: its own picture and state, and the lobby marks it
  await page.waitForFunction(() => document.getElementById('view').naturalWidth > 0, null, { timeout: WAIT_MS });
  const state = await getJson(`/rooms/${id}/api/state`);
  assert.equal(state.mode, 'two-player');
  assert.equal(state.top_level + 1, 6);
  await page.waitForSelector(`#rooms li.room.here[data-id="${id}"]`, { timeout: WAIT_MS });
  assert.match(await page.locator(`#rooms li[data-id="${id}"]`).textContent(), /E2E lobby.*Two players/s);
  assert.equal(await page.inputValue('#room-link'), `${base}/rooms/${id}/`);
  await page.click('#room-copy');
  await page.waitForFunction(() => /Link copied/.test(document.getElementById('rooms-msg').textContent), null, { timeout: WAIT_MS });
  const listed = (await getJson('/api/rooms')).rooms.find((r) => r.id === id);
  assert.equal(listed.name, 'E2E lobby');
  assert.equal(listed.levels, 6);
  await shot(page, 'lobby-new-room');
  // and a room that is not there says so, with the way back
  await page.goto(`${base}/rooms/no-such-room/`);
  await page.waitForSelector('#room-gone', { timeout: WAIT_MS });
  assert.match(await page.locator('#room-gone').textContent(), /no room “no-such-room”/i);
  assert.equal(await page.locator('#room-gone a').getAttribute('href'), '/#rooms-card');
  await page.close();
  await closeRoom(id);
});

test('on a 390x844 screen the picture is on top, whole, and a tap plays', async () => {
  const small = await newRoom({ name: 'e2e phone', levels: 6, seed: 5 });
  const page = await openPage(small.url, { viewport: PHONE, hasTouch: true, isMobile: true });
  const pic = await pictureOf(page);
  const { box } = pic;
  assert.ok(box.y >= 0 && box.x >= 0, `picture at ${box.x}, ${box.y}`);
  assert.ok(box.x + box.width <= PHONE.width + 0.5 && box.y + box.height <= PHONE.height, JSON.stringify(box));
  assert.ok(box.width >= PHONE.width - 1 && box.height >= 200, `a ${box.width}x${box.height} picture`);
  // not covered: the panel starts below it, and the picture's own corners are the picture
  const panel = await page.locator('#panel').boundingBox();
  assert.ok(panel.y >= box.y + box.height - 0.5, `panel at ${panel.y}, picture to ${box.y + box.height}`);
  const atCorners = await page.evaluate(([b]) => [[b.x + 3, b.y + 3], [b.x + b.width - 3, b.y + 3],
    [b.x + b.width / 2, b.y + b.height / 2]].map(([x, y]) => document.elementFromPoint(x, y)?.id), [box]);
  assert.deepEqual(atCorners, ['view', 'view', 'view']);
  // the phone asked a picture of its own size
  assert.ok(Math.abs(pic.width - box.width) <= STREAM_ROUNDING, `a ${pic.width} px wide picture for a ${box.width} px box`);
  await shot(page, 'phone');

  // a tap on a legal block starts its turn
  const target = await blockPixel(small.url, pic, (p) => p.legal === true && p.level !== null);
  await page.touchscreen.tap(...clientPoint(pic, target.pixel));
  await page.waitForSelector('.toast', { timeout: WAIT_MS });
  assert.match(await page.locator('.toast').first().textContent(), new RegExp(`Block ${target.block}`));
  const turn = await until('the tapped block\'s turn', async () => (await getJson(`${small.url}api/state`)).turn);
  assert.equal(turn.block, target.block);

  // a touch drag orbits this tab's camera
  const cdp = await page.context().newCDPSession(page);
  const [x, y] = clientPoint(pic, [pic.width / 2, pic.height / 2]);
  const touch = (type, px) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: px ? [{ x: px[0], y: px[1] }] : [] });
  await touch('touchStart', [x, y]);
  for (let k = 1; k <= 8; ++k) await touch('touchMove', [x - 15 * k, y]);
  await touch('touchEnd');
  const orbited = await until('the phone\'s own camera', async () => {
    const v = await viewerInfo(small.url, pic.viewer);
    return v?.own_camera ? v.camera : null;
  });
  // two fingers apart zoom in
  const fingers = (type, spread) => cdp.send('Input.dispatchTouchEvent', { type,
    touchPoints: spread === null ? [] : [{ x: x - spread, y, id: 1 }, { x: x + spread, y, id: 2 }] });
  await fingers('touchStart', 30);
  for (let k = 1; k <= 8; ++k) await fingers('touchMove', 30 + 8 * k);
  await fingers('touchEnd', null);
  await until('the pinch to zoom in', async () =>
    (await viewerInfo(small.url, pic.viewer)).camera.distance < orbited.distance * 0.7);
  await page.close();
  await closeRoom(small.id);
});

test('after a server restart the page takes a new viewer and gets its picture and its view back', async () => {
  const page = await openPage('/');
  const pic = await pictureOf(page);
  await page.mouse.move(...clientPoint(pic, [pic.width / 2, pic.height / 2]));
  await page.mouse.wheel(0, 300);  // zoom out: a camera of its own
  const mine = await until('a camera of its own', async () => {
    const v = await viewerInfo('/', pic.viewer);
    return v?.own_camera ? v.camera : null;
  }).catch(async (e) => {
    const why = { page: await pictureOf(page), toasts: await page.locator('.toast').allTextContents(),
      viewers: (await getJson('/api/viewers')).viewers };
    throw new Error(`${e.message}: ${JSON.stringify(why)}`);
  });
  const port = new URL(base).port;
  const exited = new Promise((r) => server.once('exit', r));
  server.kill('SIGTERM');
  await exited;
  assert.equal(await serve(port), base);
  const again = await until('the page\'s picture from the new server', async () => {
    const p = await pictureOf(page);
    const v = p.viewer ? await viewerInfo('/', p.viewer) : null;
    return v && v.streams > 0 && p.width > 0 ? v : null;
  }, 30000);
  assert.equal(again.own_camera, true, 'the view was not carried over');
  assert.ok(Math.abs(again.camera.distance - mine.distance) < 1e-6, `distance ${again.camera.distance}, was ${mine.distance}`);
  await page.close();
});
