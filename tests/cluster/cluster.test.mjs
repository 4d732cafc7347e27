// Two `jenga serve` nodes behind nginx (scripts/cluster.sh, deploy/nginx/jenga.conf):
// a room made through /nodes/<node>/ lives on that node, /rooms/<id>/ reaches it
// there and nowhere else, and the streams come through the proxy part by part.
// Skips when there is no nginx and it cannot be installed (not root).
//   node --test tests/cluster/cluster.test.mjs   (JENGA_BIN=path/to/jenga)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = fileURLToPath(new URL('../..', import.meta.url));
const SCRIPT = join(ROOT, 'scripts', 'cluster.sh');
const BIN = resolve(process.env.JENGA_BIN || join(ROOT, 'build', 'jenga'));
// both nodes build their default room's tower; on a first run as root the
// script also installs nginx with apt-get
const START_TIMEOUT_MS = 150000;
// a turn is ~25 s simulated, paced to the wall clock (as in tests/e2e)
const TURN_TIMEOUT_MS = 150000;
// the stream renders a frame every few tens of ms: two in 10 s is slack for a loaded CI machine
const STREAM_TIMEOUT_MS = 10000;
// how long a viewer holds its stream unread: a buffering nginx starts its temp
// file once the sockets' buffers are full too, ~4 MB (4 s of 960x540 frames)
// on a Debian 12 kernel's defaults
const STALL_MS = 8000;
// a turn's first phase is published within a step of the select
const EVENT_TIMEOUT_MS = 10000;
// the script gives nginx 3 s and then its nodes 10 s to end before it kills them
const STOP_TIMEOUT_MS = 30000;
const POLL_MS = 250;

let cluster;  // { proc, base, pids, exited } once started
let skipReason = null;
let dir;
const rooms = {};  // node name -> room as POST /api/rooms answered

const freePort = () =>
  new Promise((res, rej) => {
    const s = createServer();
    s.once('error', rej);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => res(port));
    });
  });

const alive = (pid) => {
  try {
    process.kill(pid, 0);
    return true;
  } catch (e) {
    return e.code === 'EPERM';
  }
};

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// the promise's value, or `otherwise` after ms; the timer goes with it, so no
// test leaves the runner waiting for it to fire
function within(promise, ms, otherwise = null) {
  let timer;
  const late = new Promise((r) => { timer = setTimeout(() => r(otherwise), ms); });
  return Promise.race([promise, late]).finally(() => clearTimeout(timer));
}

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'jenga-cluster-'));
  const port = await freePort();
  const proc = spawn('bash', [SCRIPT, '--port', String(port), '--nodes', '2', '--bin', BIN, '--dir', dir,
    '--', '--levels', '6', '--seed', '3'], { stdio: ['ignore', 'pipe', 'pipe'] });
  // 'close', not 'exit': by then the last of its stderr is in
  const exited = new Promise((r) => proc.on('close', (code, signal) => r({ code, signal })));
  let out = '', err = '';
  proc.stderr.on('data', (d) => { err += d; });
  const started = await new Promise((res) => {
    const timer = setTimeout(() => res(null), START_TIMEOUT_MS);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/cluster serving on (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); res(m[1]); }
    });
    exited.then(() => { clearTimeout(timer); res(null); });
  });
  cluster = { proc, exited, base: started, pids: [...out.matchAll(/pid (\d+)/g)].map((m) => Number(m[1])) };
  if (started) return;
  const { code } = await within(exited, 1000, { code: null });
  // exit status 3 is the script's "no nginx, and not root to install it"
  if (code === 3) {
    skipReason = `no nginx: ${err.trim().split('\n').pop()}`;
    return;
  }
  throw new Error(`scripts/cluster.sh did not start (exit ${code})\nstdout:\n${out}\nstderr:\n${err}`);
});

after(async () => {
  // a test that failed before the stop test leaves the cluster up
  if (cluster && cluster.proc.exitCode === null && cluster.proc.signalCode === null) {
    cluster.proc.kill('SIGTERM');
    await within(cluster.exited, STOP_TIMEOUT_MS);
  }
  for (const pid of cluster?.pids ?? []) if (alive(pid)) process.kill(pid, 'SIGKILL');
  if (dir) rmSync(dir, { recursive: true, force: true });
});

async function call(path, body) {
  const init = body === undefined ? {} : { method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify(body) };
  const res = await fetch(cluster.base + path, init);
  const text = await res.text();
  let json = null;
  try { json = JSON.parse(text); } catch { /* the assertion shows the text */ }
  return { status: res.status, headers: res.headers, json, text };
}

async function stateOf(room) {
  const r = await call(`/rooms/${room.id}/api/state`);
  assert.equal(r.status, 200, `GET /rooms/${room.id}/api/state: ${r.text}`);
  return r.json;
}

// a long response read as it comes; until() returns once enough(bytes) holds,
// the response ends, or the time given at opening runs out
async function openStream(path, ms) {
  const ctl = new AbortController();
  const timer = setTimeout(() => ctl.abort(), ms);
  let res;
  try {
    res = await fetch(cluster.base + path, { signal: ctl.signal });
  } catch (e) {
    clearTimeout(timer);
    throw new Error(`GET ${path}: no answer in ${ms} ms (${e.message})`);
  }
  const reader = res.body.getReader();
  let bytes = Buffer.alloc(0);
  return {
    res,
    async until(enough) {
      try {
        while (!enough(bytes)) {
          const { value, done } = await reader.read();
          if (done) break;
          bytes = Buffer.concat([bytes, value]);
        }
      } catch (e) {
        if (e.name !== 'AbortError') throw e;
      }
      return bytes;
    },
    close() {
      clearTimeout(timer);
      ctl.abort();
    },
  };
}

const JPEG_SOI = Buffer.from([0xff, 0xd8, 0xff]);
function count(bytes, needle) {
  let n = 0;
  for (let i = bytes.indexOf(needle); i >= 0; i = bytes.indexOf(needle, i + needle.length)) n++;
  return n;
}

// a block the policy lets the player take now, the middle one of a middle
// level when there is one: the turn is then an ordinary push and pull
function takeableBlock(state) {
  const ok = state.tower.filter((b) => b.legal && !b.tight && !b.risky);
  const pool = ok.length ? ok : state.tower.filter((b) => b.legal);
  assert.ok(pool.length > 0, 'no legal block in the tower');
  const mid = state.levels / 2;
  const score = (b) => Math.abs(b.level - mid) + (b.slot === 1 ? 0 : 0.5);
  return pool.reduce((best, b) => (score(b) < score(best) ? b : best));
}

test('a room made through /nodes/<node>/ is made on that node and reached by its id', async (t) => {
  if (skipReason) return t.skip(skipReason);
  for (const [node, seed] of [['a', 11], ['b', 12]]) {
    const r = await call(`/nodes/${node}/api/rooms`, { levels: 6, seed, mode: 'one-player' });
    assert.equal(r.status, 201, `POST /nodes/${node}/api/rooms: ${r.text}`);
    assert.match(r.json.room.id, new RegExp(`^${node}-[0-9a-f]+$`));
    rooms[node] = r.json.room;
  }
  // each node lists its own room and not the other's; no prefix is node a
  const listed = async (path) => (await call(path)).json.rooms.map((r) => r.id);
  for (const [path, mine, theirs] of [['/nodes/a/api/rooms', 'a', 'b'], ['/nodes/b/api/rooms', 'b', 'a'],
    ['/api/rooms', 'a', 'b']]) {
    const ids = await listed(path);
    assert.ok(ids.includes(rooms[mine].id), `${path}: ${ids}`);
    assert.ok(!ids.includes(rooms[theirs].id), `${path}: ${ids}`);
  }
  // /rooms/<id>/ finds the room, which lives only on the node in its name
  for (const [node, seed] of [['a', 11], ['b', 12]]) {
    const s = await stateOf(rooms[node]);
    assert.equal(s.seed, seed);
    assert.equal(s.levels, 6);
    assert.equal(s.turns, 0);
  }
  const page = await call(`/rooms/${rooms.b.id}/`);
  assert.equal(page.status, 200);
  assert.match(page.headers.get('content-type'), /text\/html/);
  assert.equal((await call('/rooms/main/api/state')).status, 200);
});

test('the live picture of each room comes through the proxy part by part', { timeout: 60000 }, async (t) => {
  if (skipReason) return t.skip(skipReason);
  assert.ok(rooms.a && rooms.b, 'the rooms were not made');
  for (const room of [rooms.a, rooms.b]) {
    const path = `/rooms/${room.id}/stream.mjpg`;
    const stream = await openStream(path, STREAM_TIMEOUT_MS);
    let bytes;
    try {
      bytes = await stream.until((b) => count(b, JPEG_SOI) >= 2 && count(b, '--frame') >= 2);
    } finally {
      stream.close();
    }
    assert.equal(stream.res.status, 200);
    assert.match(stream.res.headers.get('content-type'), /^multipart\/x-mixed-replace/);
    assert.equal(stream.res.headers.get('content-encoding'), null, 'the stream must not be compressed');
    assert.ok(count(bytes, JPEG_SOI) >= 2,
      `${path}: ${count(bytes, JPEG_SOI)} JPEG part(s), ${bytes.length} bytes in ${STREAM_TIMEOUT_MS} ms`);
  }
  // a viewer that stops reading: a buffering proxy would go on taking frames
  // from the node into a temp file (up to 1 GB), and says so in its log
  const path = `/rooms/${rooms.a.id}/stream.mjpg`;
  const buffered = () => readFileSync(join(dir, 'error.log'), 'utf8').match(/.*buffered to a temporary file.*/)?.[0];
  const stream = await openStream(path, STALL_MS + STREAM_TIMEOUT_MS);
  try {
    await stream.until((b) => count(b, JPEG_SOI) >= 1);
    for (const end = Date.now() + STALL_MS; Date.now() < end && !buffered();) await sleep(POLL_MS);
  } finally {
    stream.close();
  }
  assert.equal(buffered(), undefined, `nginx buffered ${path}`);
});

test('a select through the proxy plays a turn in its room and in no other', { timeout: 2 * TURN_TIMEOUT_MS + 30000 },
  async (t) => {
    if (skipReason) return t.skip(skipReason);
    assert.ok(rooms.a && rooms.b, 'the rooms were not made');
    for (const [room, other] of [[rooms.a, rooms.b], [rooms.b, rooms.a]]) {
      const before = await stateOf(room);
      const otherBefore = await stateOf(other);
      assert.equal(before.turn, null);
      const block = takeableBlock(before);

      const events = await openStream(`/rooms/${room.id}/api/events`, EVENT_TIMEOUT_MS);
      let text;
      try {
        assert.equal(events.res.status, 200);
        assert.match(events.res.headers.get('content-type'), /^text\/event-stream/);
        assert.equal(events.res.headers.get('content-encoding'), null, 'the events must not be compressed');
        const sel = await call(`/rooms/${room.id}/api/select`, { block: block.id });
        assert.equal(sel.status, 202, `select block ${block.id} in ${room.id}: ${sel.text}`);
        // the turn's first phase, while the stream stays open
        text = (await events.until((b) => /^event: \w+/m.test(b.toString()))).toString();
      } finally {
        events.close();
      }
      assert.match(text, /^event: \w+/m, `no event from ${room.id} within ${EVENT_TIMEOUT_MS} ms: ${JSON.stringify(text)}`);

      const deadline = Date.now() + TURN_TIMEOUT_MS;
      let s = before;
      while (Date.now() < deadline) {
        s = await stateOf(room);
        const o = await stateOf(other);
        assert.equal(o.turn, null, `${other.id} started a turn from a select in ${room.id}`);
        assert.equal(o.next, null, `${other.id} queued a block from a select in ${room.id}`);
        assert.equal(o.turns, otherBefore.turns, `${other.id} played a turn from a select in ${room.id}`);
        if (s.turns === before.turns + 1 && s.turn === null) break;
        await sleep(POLL_MS);
      }
      assert.equal(s.turns, before.turns + 1, `the turn in ${room.id} did not end in ${TURN_TIMEOUT_MS} ms`);
      assert.equal(s.turn, null);
      const last = s.history[s.history.length - 1];
      assert.equal(last.block, block.id);
      assert.equal(typeof last.outcome, 'string');
    }
  });

test('SIGTERM to the script stops nginx and every node', { timeout: STOP_TIMEOUT_MS + 10000 }, async (t) => {
  if (skipReason) return t.skip(skipReason);
  // the nodes' pids, then nginx's, as the script printed them
  assert.equal(cluster.pids.length, 3, `pids printed: ${cluster.pids}`);
  cluster.proc.kill('SIGTERM');
  const end = await within(cluster.exited, STOP_TIMEOUT_MS);
  assert.ok(end, `scripts/cluster.sh still runs ${STOP_TIMEOUT_MS} ms after SIGTERM`);
  assert.equal(end.code, 143, `exit ${JSON.stringify(end)}`);
  for (const pid of cluster.pids) assert.ok(!alive(pid), `pid ${pid} still runs`);
  await assert.rejects(fetch(cluster.base + '/api/rooms'), 'the proxy still answers');
});
