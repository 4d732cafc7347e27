// End to end in headless Chromium: lab mode (issue 9). The real server, the
// real page: a slider moves the arm through its servos, a typed pose gets
// its IK rows, a preview changes the picture, a plan is executed and the
// tool reaches the pose, an unreachable pose is refused in words.
//   node --test tests/e2e/lab.test.mjs   (JENGA_BIN=path/to/jenga;
//   JENGA_LAB_SCREENSHOT=file.png also keeps a picture of the lab)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, startServer } from './serve.mjs';

// the tolerances for the executed plan: the physical tool at the pose
const POSITION_TOLERANCE = 0.001;  // m
const ANGLE_TOLERANCE = 0.01;      // rad
const MOTION_TIMEOUT_MS = 60000;   // a bound on a wait, paced to the wall clock

let server, base, browser, sessions, page;

before(async () => {
  sessions = mkdtempSync(join(tmpdir(), 'jenga-e2e-lab-'));
  ({ server, base } = await startServer(['--levels', '8', '--seed', '3', '--sessions', sessions]));
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
  page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  await page.goto(base + '/');
  await page.waitForFunction(() => document.getElementById('view').naturalWidth > 0, null, { timeout: 20000 });
  await page.click('#mode-lab');
  await page.waitForSelector('#lab-panel:not([hidden])');
  // the sliders show the arm's joints once /api/lab has answered
  await page.waitForFunction(() => document.getElementById('lab-tool-xyz').textContent !== '—', null, { timeout: 10000 });
});

after(async () => {
  await browser?.close();
  server?.kill('SIGTERM');
  rmSync(sessions, { recursive: true, force: true });
});

const getJson = async (path) => (await fetch(base + path)).json();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, check, timeout = MOTION_TIMEOUT_MS) {
  const deadline = Date.now() + timeout;
  for (;;) {
    const v = await check();
    if (v) return v;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await sleep(100);
  }
}

// R = Rz(yaw) Ry(pitch) Rx(roll) (robots/lie.h)
function rpyMatrix([r, p, y]) {
  const [cr, sr, cp, sp, cy, sy] = [Math.cos(r), Math.sin(r), Math.cos(p), Math.sin(p), Math.cos(y), Math.sin(y)];
  return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
    [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
    [-sp, cp * sr, cp * cr]];
}
// the angle of R_a^T R_b
function rotationAngle(a, b) {
  const A = rpyMatrix(a), B = rpyMatrix(b);
  let trace = 0;
  for (let i = 0; i < 3; ++i) for (let k = 0; k < 3; ++k) trace += A[k][i] * B[k][i];
  return Math.acos(Math.max(-1, Math.min(1, (trace - 1) / 2)));
}

async function typePose(position, rpy) {
  const deg = (v) => ((v * 180) / Math.PI).toFixed(4);
  await page.fill('#lab-tx', position[0].toFixed(5));
  await page.fill('#lab-ty', position[1].toFixed(5));
  await page.fill('#lab-tz', position[2].toFixed(5));
  await page.fill('#lab-troll', deg(rpy[0]));
  await page.fill('#lab-tpitch', deg(rpy[1]));
  await page.fill('#lab-tyaw', deg(rpy[2]));
}

test('a slider moves the joint, as /api/state sees it', async () => {
  await page.selectOption('#lab-arm', 'pusher');
  const q6 = (await getJson('/api/state')).arms[0].joints[5];
  const target = q6 + 0.5;
  await page.evaluate((v) => {
    const s = document.getElementById('lab-j6');
    s.value = String(v);
    s.dispatchEvent(new Event('input', { bubbles: true }));
    s.dispatchEvent(new Event('change', { bubbles: true }));
  }, target);
  // the slider's step is 1 mrad
  await until('joint 6 to reach the slider', async () => {
    const s = await getJson('/api/state');
    return Math.abs(s.arms[0].joints[5] - target) < 0.002 && s.arms[0].phase === 'idle';
  });
});

let target;

test('a typed reachable pose shows its IK rows; a preview changes the picture', async () => {
  const lab = await getJson('/api/lab');
  const now = lab.arms[0].tool_pose;
  // 3 cm up and 3 cm aside, same orientation: inside the pusher's workspace
  target = { position: [now.position[0], now.position[1] + 0.03, now.position[2] + 0.03], rpy: now.rpy };
  await typePose(target.position, target.rpy);
  await page.click('#lab-solve');
  await page.waitForSelector('#lab-rows tbody tr', { timeout: 10000 });
  const rows = await page.locator('#lab-rows tbody tr').count();
  assert.ok(rows >= 1 && rows <= 8, `${rows} rows`);
  assert.match(await page.locator('#lab-newton').textContent(), /Newton-Raphson from the current joints: converged, \d+ iterations/);
  const before = await page.locator('#view').screenshot();
  await page.locator('#lab-rows tbody tr .lab-preview').first().click();
  await until('the ghost in the picture', async () => {
    const now = await page.locator('#view').screenshot();
    return !now.equals(before);
  }, 15000);
  const overlays = await getJson('/api/lab');
  assert.equal(overlays.ghosts.length, 1);
});

test('plan and execute: the tool reaches the pose within 1 mm and 0.01 rad', async () => {
  // the nearest solution's row, which is collision-free here (checked by the flags)
  const row = page.locator('#lab-rows tbody tr', { has: page.locator('.flag.near') });
  assert.equal(await row.count(), 1);
  assert.equal(await row.locator('.flag.bad').count(), 0, 'the nearest solution is blocked');
  await row.locator('.lab-plan-exec').click();
  await page.waitForFunction(() => /Execution: started/.test(document.getElementById('lab-plan-stats').textContent),
    null, { timeout: MOTION_TIMEOUT_MS });
  const stats = await page.locator('#lab-plan-stats').textContent();
  assert.match(stats, /RRT-Connect iterations/);
  assert.match(stats, /collision checks/);
  await until('the arm to stop', async () => (await getJson('/api/state')).arms[0].phase === 'moving', 10000).catch(() => {});
  const tool = await until('the arm at rest', async () => {
    const s = await getJson('/api/state');
    return s.arms[0].phase === 'idle' ? s.arms[0].tool_pose : null;
  });
  const d = Math.hypot(...tool.position.map((v, i) => v - target.position[i]));
  const a = rotationAngle(tool.rpy, target.rpy);
  assert.ok(d < POSITION_TOLERANCE, `tool ${(d * 1000).toFixed(3)} mm from the pose`);
  assert.ok(a < ANGLE_TOLERANCE, `tool ${a.toFixed(4)} rad from the pose`);
});

test('the lab with spheres, axes and a ghost (screenshot)', async () => {
  await page.check('#lab-spheres-stacker');
  await page.check('#lab-axes-pusher');
  const lab = await until('the overlays', async () => {
    const l = await getJson('/api/lab');
    return l.spheres.stacker && l.screw_axes.pusher ? l : null;
  });
  assert.ok(lab.spheres.stacker);
  await sleep(500);
  const shot = await page.screenshot({ path: process.env.JENGA_LAB_SCREENSHOT || join(sessions, 'lab.png') });
  assert.ok(shot.length > 10000);
});

test('an unreachable pose is refused in words', async () => {
  await typePose([0.0, 0.0, 2.0], [0, 0, 0]);
  await page.click('#lab-solve');
  await page.waitForSelector('#lab-msg:not([hidden])', { timeout: 10000 });
  const msg = await page.locator('#lab-msg').textContent();
  assert.match(msg, /mm outside the pusher's workspace/, msg);
  assert.equal(await page.locator('#lab-rows tbody tr').count(), 0);
});

test('in the lab a click on the picture picks a target point, not a block to play', async () => {
  await page.selectOption('#lab-approach', 'down');
  const box = await page.locator('#view').boundingBox();
  // the middle of the picture: the default camera looks at the tower on its pedestal
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForFunction(() => /Target on (block \d+|the table)/.test(document.getElementById('lab-msg').textContent),
    null, { timeout: 10000 });
  const z = Number(await page.inputValue('#lab-tz'));
  assert.ok(Number.isFinite(z) && z > 0, `target z ${z}`);
  const s = await getJson('/api/state');
  assert.equal(s.turn, null, 'the click started a turn');
});
