// The browser UI's game page: the side panel fed by api/state and
// api/events of this page's room, toasts and banners; the live picture and
// its camera are view.js's, the rooms card lobby.js's.
import { api, url, room, onRoomGone, isRoomGone } from '/room.js';
import { installView } from '/view.js';
import { drawHints } from '/hints.js';

const $ = (id) => document.getElementById(id);
let state = null;

function toast(message, kind = 'error') {
  const el = document.createElement('div');
  el.className = `toast ${kind}`;
  el.textContent = message;
  $('toasts').appendChild(el);
  setTimeout(() => el.remove(), kind === 'error' ? 6000 : 3500);
}

// a banner over the view while the server or the live picture is away
function banner(id, message) {
  if (isRoomGone()) return;  // the page says so instead
  let el = document.getElementById(id);
  if (!message) { el?.remove(); return; }
  if (!el) {
    el = document.createElement('div');
    el.id = id;
    el.className = 'banner';
    el.setAttribute('role', 'alert');
    $('stage').appendChild(el);
  }
  el.textContent = message;
}

const picture = installView({ toast, banner, defaultCamera: () => state?.camera });

function escapeHtml(s) { return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c])); }

// new game, autoplay
$('new-game').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const f = new FormData(ev.target);
  try {
    const lookahead = f.get('mode') === 'autoplay-lookahead';
    const body = { mode: lookahead ? 'autoplay' : f.get('mode'), levels: Number(f.get('levels')), seed: Number(f.get('seed')) };
    if (lookahead) body.autoplay = 'lookahead';
    await api('POST', url('api/game'), body);
    toast('New game', 'info');
  } catch (e) { toast(e.message); }
});
$('autoplay').addEventListener('click', async () => {
  const f = new FormData($('new-game'));
  try {
    await api('POST', url('api/game'), { mode: 'autoplay', levels: Number(f.get('levels')), seed: Number(f.get('seed')) });
  } catch (e) { toast(e.message); }
});

// the panel
const modeNames = { 'one-player': 'One player', 'two-player': 'Two players', autoplay: 'Autoplay', build: 'Build' };
function render(s) {
  state = s;
  $('mode').textContent = (modeNames[s.mode] || s.mode) + (s.hints?.lookahead ? ', look-ahead' : '');
  $('whose').textContent = s.over ? 'game over' : s.players === 2 ? `Player ${s.current_player + 1}` : (s.turn ? `turn ${s.turns + 1}` : 'your move');
  if (!s.over && s.turn) {
    $('whose').textContent += ` · block ${s.turn.block}` +
      (s.next ? ` · next: block ${s.next.block} (${s.next.phase})` : s.can_queue ? ' · click the next block to queue it' : '');
  }
  $('score').textContent = s.score.join(' : ');
  $('tower').textContent = `${s.top_level + 1} levels · ${s.tower.filter((b) => b.legal).length} blocks may be taken`;
  $('rtf').textContent = `sim ${s.sim_time.toFixed(1)} s · ${s.real_time_factor.toFixed(2)}× real time`;
  const [pusher, stacker] = s.arms;
  setPhase('pusher-phase', pusher.phase);
  setPhase('stacker-phase', stacker.phase);
  const f = pusher.force || 0;
  $('force').textContent = `${f.toFixed(2)} N`;
  $('force-bar').style.width = `${Math.min(100, (f / 3) * 100)}%`;
  const o = $('outcome');
  if (s.over && s.over_reason) {
    o.hidden = false; o.className = 'outcome failed';
    o.textContent = `Game over, the tower still stands: ${s.over_reason}.`;
  } else if (s.over) {
    o.hidden = false; o.className = 'outcome fallen';
    o.textContent = s.players === 2 ? `The tower fell — player ${s.loser + 1} loses.` : `The tower fell after ${s.score[0]} turns.`;
  } else if (s.last_outcome) {
    o.hidden = false; o.className = `outcome ${s.last_outcome.outcome}`;
    o.textContent = s.last_outcome.reason;
  } else { o.hidden = true; }
  if (s.session) $('download').href = `/api/sessions/${encodeURIComponent(s.session)}`;
  // a game the server cannot record (a full disk, an unwritable folder) goes on: say so
  const rec = $('recording');
  rec.hidden = !s.recording || s.recording.on;
  if (!rec.hidden) rec.textContent = `Not recorded: ${s.recording.error}`;
  const b = $('build');
  if (s.build) {
    b.hidden = false;
    b.textContent = s.build.done
      ? (s.build.ok ? `Built: ${s.build.placed} of ${s.build.total} blocks placed` : `Build stopped: ${s.build.reason}`)
      : `Building: ${s.build.placed} of ${s.build.total} placed · ${s.build.phase}`;
  } else { b.hidden = true; }
  drawLog(s);
  drawHints(s, toast);
}
function setPhase(id, phase) {
  const el = $(id);
  el.textContent = phase;
  el.classList.toggle('active', phase !== 'idle');
}

// the turn log, newest first, drawn from the state's history: the same after
// a reload as before it
let logKey = '';
function drawLog(s) {
  const history = s.history || [];
  const key = `${s.session}:${s.turns}:${history.length}`;
  if (key === logKey) return;
  logKey = key;
  const log = $('log');
  log.replaceChildren(...history.slice().reverse().map(turnItem));
  const earlier = (s.turns || 0) - history.length;
  if (earlier > 0) {
    const li = document.createElement('li');
    li.className = 'earlier';
    li.textContent = `… ${earlier} earlier turn${earlier > 1 ? 's' : ''} (in the session file)`;
    log.append(li);
  }
  $('log-empty').hidden = history.length > 0;
}
function turnItem(t) {
  const li = document.createElement('li');
  li.className = `o-${t.outcome}`;
  const to = t.to ? ` → level ${t.to.level}` : '';
  const figures = [t.sim_seconds != null ? `${t.sim_seconds.toFixed(1)} s` : null,
    t.peak_push_force != null ? `${t.peak_push_force.toFixed(2)} N` : null].filter(Boolean).join(', ');
  if (Array.isArray(t.phases) && t.phases.length) {
    // where the turn's time went: each phase until the next began (the last until the end)
    li.title = t.phases.map((p, i) => {
      const end = i + 1 < t.phases.length ? t.phases[i + 1].start : t.end_time;
      return `${p.arm} ${p.phase} ${(end - p.start).toFixed(1)} s`;
    }).join('\n');
  }
  li.innerHTML = `<span class="what">Block ${t.block} <span class="muted">(level ${t.from.level}${to})</span></span>` +
    `<span class="outcome-word">${escapeHtml(t.outcome)}</span>` +
    `<span class="why">${escapeHtml(t.reason)}${figures ? ` <span class="muted">· ${figures}</span>` : ''}</span>`;
  return li;
}

let away = false;  // a poll found no server: on its return, this tab takes a new viewer
async function poll() {
  try {
    render(await api('GET', url('api/state')));
    banner('server-banner', null);
    if (away) picture.renewViewer();
    away = false;
  } catch (e) {
    if (isRoomGone()) return;
    away = away || e.status === undefined;  // no answer at all (not a busy one): it may restart
    banner('server-banner', `${e.message} Retrying…`);
  }
  setTimeout(poll, 300);
}

let events = null;
function listen() {
  events = new EventSource(url('api/events'));
  events.addEventListener('refused', (ev) => toast(JSON.parse(ev.data).message));
  events.addEventListener('error', (ev) => { if (ev.data) toast(JSON.parse(ev.data).message); });
}

// a room that is not (or no longer) on the server: the page says so, plainly
onRoomGone(() => {
  events?.close();
  const view = $('view');
  view.removeAttribute('src');
  const box = document.createElement('section');
  box.id = 'room-gone';
  box.setAttribute('role', 'alert');
  const h = Object.assign(document.createElement('h1'), { textContent: `There is no room “${room.id}” here` });
  const p = Object.assign(document.createElement('p'), {
    textContent: 'This server has no room with that id: it may have closed (a room closes when nobody has used it ' +
      'for a while), or the link is mistyped. The lobby lists the rooms there are, and opens new ones.' });
  const a = Object.assign(document.createElement('a'), { href: '/#rooms-card', className: 'button primary', textContent: 'Go to the lobby' });
  box.append(h, p, a);
  document.body.replaceChildren(box);
  document.title = 'No such room — Jenga';
});

poll();
listen();
