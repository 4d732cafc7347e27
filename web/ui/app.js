// The browser UI: the live MJPEG view, picking by click, hover info, orbit
// by drag, zoom by wheel, and a side panel fed by /api/state and /api/events.
const $ = (id) => document.getElementById(id);
const view = $('view');
let state = null;
let stream = { width: 960, height: 540 };

function toast(message, kind = 'error') {
  const el = document.createElement('div');
  el.className = `toast ${kind}`;
  el.textContent = message;
  $('toasts').appendChild(el);
  setTimeout(() => el.remove(), kind === 'error' ? 6000 : 3500);
}

// a fetch that answers JSON or throws an Error whose message is for people:
// the server's own words when it sent an error, else what went wrong
async function api(method, path, body) {
  let res;
  try {
    res = await fetch(path, {
      method,
      headers: body ? { 'Content-Type': 'application/json' } : {},
      body: body ? JSON.stringify(body) : undefined,
    });
  } catch {
    throw new Error('The server is not answering. Is jenga serve still running?');
  }
  let data = null;
  try { data = await res.json(); } catch { /* empty */ }
  if (!res.ok) {
    const msg = data && data.error ? data.error.message : `The server answered ${res.status} ${res.statusText}`.trim();
    const err = new Error(msg.charAt(0).toUpperCase() + msg.slice(1));
    err.code = data?.error?.code;
    throw err;
  }
  return data;
}

// a banner over the view while the server or the live picture is away
function banner(id, message) {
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

// the live picture: a refused or broken stream says so and is retried
let streamRetry = null;
view.addEventListener('error', () => {
  banner('stream-banner', 'The live picture is not available (the server may be busy with other viewers). Retrying…');
  clearTimeout(streamRetry);
  streamRetry = setTimeout(() => { view.src = `/stream.mjpg?t=${Date.now()}`; }, 3000);
});
view.addEventListener('load', () => banner('stream-banner', null));

// pixel of the stream under a mouse event (the image is scaled to fit)
function streamPixel(ev) {
  const r = view.getBoundingClientRect();
  const x = ((ev.clientX - r.left) / r.width) * stream.width;
  const y = ((ev.clientY - r.top) / r.height) * stream.height;
  if (x < 0 || y < 0 || x >= stream.width || y >= stream.height) return null;
  return [x, y];
}

// click selects, drag orbits
let drag = null;
view.addEventListener('mousedown', (ev) => {
  if (ev.button !== 0) return;
  drag = { x: ev.clientX, y: ev.clientY, moved: false, az: state?.camera?.azimuth ?? 0, el: state?.camera?.elevation ?? 0.4 };
});
window.addEventListener('mousemove', (ev) => {
  if (drag) {
    const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
    if (Math.hypot(dx, dy) > 4) { drag.moved = true; view.classList.add('dragging'); }
    if (drag.moved) orbit(drag.az - dx * 0.008, Math.max(-0.2, Math.min(1.45, drag.el + dy * 0.006)));
  }
});
window.addEventListener('mouseup', async (ev) => {
  if (!drag) return;
  const wasDrag = drag.moved;
  drag = null;
  view.classList.remove('dragging');
  if (wasDrag) return;
  const px = streamPixel(ev);
  if (!px) return;
  try {
    const r = await api('POST', '/api/select', { pixel: px });
    toast(r.queued ? `Block ${r.block} is next: the pusher starts on it once the stacker has the block in play`
                   : `Block ${r.block}: the robots are on it`, 'info');
  } catch (e) { toast(e.message); }
});

let orbitPending = null, orbitBusy = false;
async function orbit(azimuth, elevation, distance) {
  orbitPending = { azimuth, elevation, ...(distance ? { distance } : {}) };
  if (orbitBusy) return;
  orbitBusy = true;
  while (orbitPending) {
    const body = orbitPending; orbitPending = null;
    try {
      const cam = await api('POST', '/api/camera', body);
      if (state) state.camera = cam;
    } catch (e) { toast(e.message); }
  }
  orbitBusy = false;
}
view.addEventListener('wheel', (ev) => {
  ev.preventDefault();
  const c = state?.camera; if (!c) return;
  const d = Math.max(0.4, Math.min(3.0, c.distance * (ev.deltaY > 0 ? 1.1 : 1 / 1.1)));
  c.distance = d;
  orbit(c.azimuth, c.elevation, d);
}, { passive: false });

// hover: which block, and may it be taken
let hoverTimer = null;
view.addEventListener('mousemove', (ev) => {
  if (drag) return;
  clearTimeout(hoverTimer);
  hoverTimer = setTimeout(async () => {
    const px = streamPixel(ev);
    const tip = $('tip');
    if (!px) { tip.hidden = true; return; }
    try {
      const p = await api('GET', `/api/pick?x=${px[0].toFixed(1)}&y=${px[1].toFixed(1)}`);
      if (p.block === null) { tip.hidden = true; return; }
      const where = p.level === null || p.level === undefined ? 'in play' : `level ${p.level}, slot ${p.slot}`;
      tip.innerHTML = `<b>Block ${p.block}</b> · ${where}<br>` +
        (p.legal ? '<span class="ok">may be taken: click</span>' : `<span class="no">${escapeHtml(p.why_not || 'may not be taken')}</span>`);
      const r = $('stage').getBoundingClientRect();
      tip.style.left = `${ev.clientX - r.left}px`;
      tip.style.top = `${ev.clientY - r.top}px`;
      tip.hidden = false;
    } catch { tip.hidden = true; }
  }, 60);
});
view.addEventListener('mouseleave', () => { $('tip').hidden = true; });

function escapeHtml(s) { return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c])); }

// new game, autoplay
$('new-game').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const f = new FormData(ev.target);
  try {
    await api('POST', '/api/game', { mode: f.get('mode'), levels: Number(f.get('levels')), seed: Number(f.get('seed')) });
    toast('New game', 'info');
  } catch (e) { toast(e.message); }
});
$('autoplay').addEventListener('click', async () => {
  const f = new FormData($('new-game'));
  try {
    await api('POST', '/api/game', { mode: 'autoplay', levels: Number(f.get('levels')), seed: Number(f.get('seed')) });
  } catch (e) { toast(e.message); }
});

// the panel
const modeNames = { 'one-player': 'One player', 'two-player': 'Two players', autoplay: 'Autoplay', build: 'Build' };
function render(s) {
  state = s;
  stream = s.stream || stream;
  $('mode').textContent = modeNames[s.mode] || s.mode;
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
  const b = $('build');
  if (s.build) {
    b.hidden = false;
    b.textContent = s.build.done
      ? (s.build.ok ? `Built: ${s.build.placed} of ${s.build.total} blocks placed` : `Build stopped: ${s.build.reason}`)
      : `Building: ${s.build.placed} of ${s.build.total} placed · ${s.build.phase}`;
  } else { b.hidden = true; }
  drawLog(s);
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

async function poll() {
  try {
    render(await api('GET', '/api/state'));
    banner('server-banner', null);
  } catch (e) {
    banner('server-banner', `${e.message} Retrying…`);
  }
  setTimeout(poll, 300);
}

function listen() {
  const es = new EventSource('/api/events');
  es.addEventListener('refused', (ev) => toast(JSON.parse(ev.data).message));
  es.addEventListener('error', (ev) => { if (ev.data) toast(JSON.parse(ev.data).message); });
}

poll();
listen();
