// Watching a recorded game (issue 19): this tab's own picture stream plays a
// session's recorded motion instead of the live game (POST api/playback with
// this tab's viewer). A player bar over the picture: play / pause, a timeline
// with the turns marked (seek by dragging it or clicking a mark), the speed
// (0.25-8x), the time, and "Back to live". The camera still orbits and zooms;
// a click on the picture selects nothing while a recording plays.
import { api, url, viewer, onViewer } from '/room.js';
import { picture } from '/view.js';

const SYNC_MS = 2000;  // the server's clock, again: it is the one the picture follows
const TICK_MS = 200;   // the bar's own clock between syncs
const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];

let bar = null;       // the player's elements, made once
let clock = null;     // {t, duration, speed, playing, at}: the last status and when it came (performance.now())
let syncTimer = null, tickTimer = null;
let seeking = false;  // the user holds the timeline: the bar does not move it
let savedPick = null; // what a click did before (lab mode's pick, or null)
let notify = (m) => console.warn(m);

const clockText = (s) => {
  const t = Math.max(0, Math.floor(s));
  return `${Math.floor(t / 60)}:${String(t % 60).padStart(2, '0')}`;
};
function el(tag, props = {}, children = []) {
  const e = Object.assign(document.createElement(tag), props);
  for (const c of children) e.append(c);
  return e;
}

function build() {
  const play = el('button', { type: 'button', id: 'player-play', textContent: 'Pause', title: 'play or pause' });
  const seek = el('input', { type: 'range', id: 'player-seek', min: '0', max: '1', step: '0.01', value: '0',
    title: 'seek', ariaLabel: 'time in the recording' });
  const marks = el('div', { className: 'player-marks' });
  const time = el('span', { id: 'player-time', className: 'player-time', textContent: '0:00 / 0:00' });
  const speed = el('select', { id: 'player-speed', title: 'speed' },
    SPEEDS.map((v) => el('option', { value: String(v), textContent: `${v}×`, selected: v === 1 })));
  const live = el('button', { type: 'button', id: 'player-live', textContent: 'Back to live', className: 'primary' });
  const title = el('div', { id: 'player-title', className: 'player-title' });
  const root = el('div', { id: 'player', role: 'group', ariaLabel: 'recorded game', hidden: true }, [
    title,
    el('div', { className: 'player-row' }, [play, el('div', { className: 'player-timeline' }, [marks, seek]), time, speed, live]),
  ]);
  document.getElementById('stage').append(root);
  play.addEventListener('click', () => send({ playing: !(clock && clock.playing) }));
  seek.addEventListener('input', () => { seeking = true; time.textContent = `${clockText(Number(seek.value))} / ${clockText(clock ? clock.duration : 0)}`; });
  seek.addEventListener('change', () => { seeking = false; send({ t: Number(seek.value) }); });
  speed.addEventListener('change', () => send({ speed: Number(speed.value) }));
  live.addEventListener('click', () => stop());
  const style = el('style', { textContent: `
#player { position: absolute; left: 10px; right: 10px; top: 10px; padding: 8px 10px; border-radius: 8px;
  background: rgba(20,24,30,.86); color: #fff; font-size: 12px; display: flex; flex-direction: column; gap: 4px; }
#player[hidden] { display: none; }
.player-row { display: flex; align-items: center; gap: 8px; }
.player-row button, .player-row select { flex: none; width: auto; margin: 0; padding: 4px 8px; }
.player-timeline { position: relative; flex: 1; min-width: 80px; }
.player-timeline input { margin: 0; padding: 0; width: 100%; }
.player-marks { position: absolute; left: 0; right: 0; top: -7px; height: 6px; }
.player-mark { position: absolute; width: 3px; height: 6px; margin-left: -1px; border-radius: 1px; background: #8b96a5; cursor: pointer; }
.player-mark.standing { background: #3fb950; } .player-mark.tight, .player-mark.risky { background: #d29922; }
.player-mark.fallen, .player-mark.failed { background: #f85149; }
.player-time { font-variant-numeric: tabular-nums; white-space: nowrap; }
.player-title { overflow: hidden; text-overflow: ellipsis; white-space: nowrap; opacity: .85; }
@media (max-width: 900px) { .player-row { flex-wrap: wrap; } #player { left: 6px; right: 6px; top: 6px; } }` });
  document.head.append(style);
  bar = { root, play, seek, marks, time, speed, title };
}

// the status the server answered: the bar follows it
function show(s) {
  if (s.live) return leave();
  clock = { t: s.t, duration: s.duration, speed: s.speed, playing: s.playing, at: performance.now() };
  bar.root.hidden = false;
  bar.root.dataset.session = s.session;
  bar.seek.max = String(s.duration);
  bar.speed.value = String(s.speed);
  bar.title.textContent = `Recording: ${s.session} · ${s.mode} · recorded by ${s.recorded_by}` +
    (s.cut ? ' · cut short (the server stopped while it recorded)' : '');
  const key = `${s.session}:${s.turns.length}`;
  if (bar.marks.dataset.key !== key) {
    bar.marks.dataset.key = key;
    bar.marks.replaceChildren(...s.turns.map((m) => {
      const mark = el('span', { className: `player-mark ${m.outcome}`, title: `${clockText(m.t)} · block ${m.block}: ${m.outcome}` });
      mark.style.left = `${s.duration > 0 ? (100 * m.t) / s.duration : 0}%`;
      mark.addEventListener('click', () => send({ t: m.t }));
      return mark;
    }));
  }
  tick();
}
function now() {
  if (!clock) return 0;
  const t = clock.playing ? clock.t + ((performance.now() - clock.at) / 1000) * clock.speed : clock.t;
  return Math.min(clock.duration, t);
}
function tick() {
  if (!clock) return;
  const t = now();
  const ended = t >= clock.duration;
  bar.play.textContent = clock.playing && !ended ? 'Pause' : ended ? 'Replay' : 'Play';
  if (!seeking) {
    bar.seek.value = String(t);
    bar.time.textContent = `${clockText(t)} / ${clockText(clock.duration)}`;
  }
}

async function send(change) {
  if (!viewer.id) return;
  try {
    show(await api('POST', url('api/playback'), { viewer: viewer.id, ...change }));
  } catch (e) { notify(e.message); }
}
async function sync() {
  if (!viewer.id || !clock) return;
  try {
    show(await api('GET', url(`api/playback?viewer=${encodeURIComponent(viewer.id)}`)));
  } catch { leave(); }  // the viewer is gone (a restart): its picture is live again
}

// start watching session `id` in this tab's picture
export async function watch(id, toast) {
  if (toast) notify = toast;
  if (!bar) build();
  if (!viewer.id) return notify('the picture is not connected yet; try again in a moment');
  try {
    show(await api('POST', url('api/playback'), { viewer: viewer.id, session: id, t: 0, playing: true, speed: 1 }));
  } catch (e) { return notify(e.message); }
  // on a narrow page the picture is above the panel: show it
  document.getElementById('stage').scrollIntoView({ block: 'nearest' });
  if (!savedPick) {
    savedPick = { fn: picture.onPick };
    picture.onPick = () => notify('You are watching a recording: press "Back to live" to play');
  }
  clearInterval(syncTimer); clearInterval(tickTimer);
  syncTimer = setInterval(sync, SYNC_MS);
  tickTimer = setInterval(tick, TICK_MS);
}

async function stop() {
  try { await api('POST', url('api/playback'), { viewer: viewer.id, live: true }); } catch { /* live anyway below */ }
  leave();
}
function leave() {
  clearInterval(syncTimer); clearInterval(tickTimer);
  clock = null;
  if (bar) { bar.root.hidden = true; delete bar.root.dataset.session; }
  if (savedPick) { picture.onPick = savedPick.fn; savedPick = null; }
}

// a new viewer (the server forgot the last) starts live
onViewer(() => { if (clock) leave(); });
