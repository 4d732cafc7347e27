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

async function api(method, path, body) {
  const res = await fetch(path, {
    method,
    headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  let data = null;
  try { data = await res.json(); } catch { /* empty */ }
  if (!res.ok) {
    const msg = data && data.error ? data.error.message : `${res.status} ${res.statusText}`;
    throw new Error(msg);
  }
  return data;
}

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
    toast(`Block ${r.block}: the robots are on it`, 'info');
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
    $('log').innerHTML = '';
    toast('New game', 'info');
  } catch (e) { toast(e.message); }
});
$('autoplay').addEventListener('click', async () => {
  const f = new FormData($('new-game'));
  try {
    await api('POST', '/api/game', { mode: 'autoplay', levels: Number(f.get('levels')), seed: Number(f.get('seed')) });
    $('log').innerHTML = '';
  } catch (e) { toast(e.message); }
});

// the panel
const modeNames = { 'one-player': 'One player', 'two-player': 'Two players', autoplay: 'Autoplay' };
function render(s) {
  state = s;
  stream = s.stream || stream;
  $('mode').textContent = modeNames[s.mode] || s.mode;
  $('whose').textContent = s.over ? 'game over' : s.players === 2 ? `Player ${s.current_player + 1}` : (s.turn ? `turn ${s.turns + 1}` : 'your move');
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
  if (s.over) {
    o.hidden = false; o.className = 'outcome fallen';
    o.textContent = s.players === 2 ? `The tower fell — player ${s.loser + 1} loses.` : `The tower fell after ${s.score[0]} turns.`;
  } else if (s.last_outcome) {
    o.hidden = false; o.className = `outcome ${s.last_outcome.outcome}`;
    o.textContent = s.last_outcome.reason;
  } else { o.hidden = true; }
  if (s.session) $('download').href = `/api/sessions/${encodeURIComponent(s.session)}`;
}
function setPhase(id, phase) {
  const el = $(id);
  el.textContent = phase;
  el.classList.toggle('active', phase !== 'idle');
}

function logTurn(t) {
  const li = document.createElement('li');
  li.className = `o-${t.outcome}`;
  const to = t.to ? ` → level ${t.to.level}` : '';
  li.textContent = `Block ${t.block} (level ${t.from.level}${to}): ${t.outcome} — ${t.reason} [${t.sim_seconds.toFixed(1)} s, ${t.peak_push_force.toFixed(2)} N]`;
  $('log').prepend(li);
}

async function poll() {
  try { render(await api('GET', '/api/state')); } catch (e) { /* the server may restart */ }
  setTimeout(poll, 300);
}

function listen() {
  const es = new EventSource('/api/events');
  es.addEventListener('turn', (ev) => logTurn(JSON.parse(ev.data)));
  es.addEventListener('refused', (ev) => toast(JSON.parse(ev.data).message));
  es.addEventListener('error', (ev) => { if (ev.data) toast(JSON.parse(ev.data).message); });
}

poll();
listen();
