// Video exports (issue 8): a "Sessions" card listing the recorded sessions,
// each with a "Watch" button (playback.js: the recorded game in this tab's
// picture) and an "Export video" button. An export is a job on the server
// (POST /api/sessions/{id}/export, with the size, the frame rate and the
// view the stream has now); the card polls GET /api/exports/{job} for its
// progress and offers the finished MP4 for download (streamed from disk).
// Sessions and exports are the server's, not a room's: absolute URLs.
import { picture } from '/view.js';
import { watch } from '/playback.js';

const POLL_MS = 500;

async function api(method, path, body) {
  const res = await fetch(path, {
    method,
    headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  let data = null;
  try { data = await res.json(); } catch { /* not JSON */ }
  if (!res.ok) throw new Error(data && data.error ? data.error.message : `${res.status} ${res.statusText}`);
  return data;
}

function el(tag, props = {}, children = []) {
  const { dataset, ...rest } = props;
  const e = Object.assign(document.createElement(tag), rest);
  Object.assign(e.dataset, dataset || {});  // dataset itself is read-only
  for (const c of children) e.append(c);
  return e;
}

const kb = (bytes) => (bytes >= 1 << 20 ? `${(bytes / (1 << 20)).toFixed(1)} MB` : `${Math.ceil(bytes / 1024)} KB`);

function buildCard() {
  const size = el('select', { id: 'export-size', title: 'video size' }, [
    el('option', { value: '1280x720', textContent: '1280×720', selected: true }),
    el('option', { value: '960x540', textContent: '960×540' }),
    el('option', { value: '640x360', textContent: '640×360' }),
  ]);
  const fps = el('select', { id: 'export-fps', title: 'frames a second' }, [
    el('option', { value: '30', textContent: '30 fps', selected: true }),
    el('option', { value: '60', textContent: '60 fps' }),
    el('option', { value: '15', textContent: '15 fps' }),
  ]);
  const refresh = el('button', { type: 'button', id: 'sessions-refresh', textContent: 'Refresh' });
  const list = el('ul', { id: 'sessions', className: 'sessions' });
  const card = el('section', { className: 'card', id: 'sessions-card' }, [
    el('h2', { textContent: 'Sessions' }),
    el('div', { className: 'buttons' }, [size, fps]),
    el('p', { className: 'muted small', textContent: 'Videos use the view you see now.' }),
    list,
    el('div', { className: 'buttons' }, [refresh]),
  ]);
  refresh.addEventListener('click', () => refreshList(list));
  return { card, list };
}

// one job's progress in `slot` until it is done, failed or cancelled
async function follow(job, slot) {
  const bar = el('div', { className: 'export-bar' });
  const gauge = el('div', { className: 'gauge', title: 'export progress' }, [bar]);
  const words = el('span', { className: 'muted small export-words', textContent: 'queued' });
  slot.replaceChildren(gauge, words);
  slot.scrollIntoView({ block: 'nearest' });
  for (;;) {
    let s;
    try {
      s = await api('GET', `/api/exports/${encodeURIComponent(job.id)}`);
    } catch (e) {
      words.textContent = `export lost: ${e.message}`;
      return;
    }
    bar.style.width = `${Math.round(100 * s.progress)}%`;
    if (s.state === 'done') {
      const link = el('a', {
        className: 'button export-download',
        href: s.file,
        download: s.session.replace(/\.jsonl$/, '.mp4'),
        textContent: `Download video (${kb(s.bytes)})`,
      });
      slot.replaceChildren(link);
      slot.scrollIntoView({ block: 'nearest' });
      return;
    }
    if (s.state === 'failed' || s.state === 'cancelled') {
      slot.replaceChildren(el('span', { className: 'export-error', textContent: `Export ${s.state}: ${s.error}` }));
      return;
    }
    words.textContent = s.state === 'queued' ? 'queued' : `${s.frames_done} / ${s.frames_total} frames`;
    await new Promise((r) => setTimeout(r, POLL_MS));
  }
}

async function startExport(id, slot, button) {
  const [width, height] = document.getElementById('export-size').value.split('x').map(Number);
  const fps = Number(document.getElementById('export-fps').value);
  // the view this tab sees now (its own camera, or the room's)
  const c = picture.camera();
  const view = c ? { azimuth: c.azimuth, elevation: c.elevation, distance: c.distance, target: c.target } : {};
  button.disabled = true;
  try {
    const job = await api('POST', `/api/sessions/${encodeURIComponent(id)}/export`, { width, height, fps, ...view });
    await follow(job, slot);
  } catch (e) {
    slot.replaceChildren(el('span', { className: 'export-error', textContent: e.message }));
  } finally {
    button.disabled = false;
  }
}

async function refreshList(list) {
  let sessions;
  try {
    sessions = (await api('GET', '/api/sessions')).sessions;
  } catch (e) {
    list.replaceChildren(el('li', { className: 'export-error', textContent: e.message }));
    return;
  }
  if (!sessions.length) {
    list.replaceChildren(el('li', { className: 'muted', textContent: 'No recorded sessions yet.' }));
    return;
  }
  list.replaceChildren(...sessions.map((s) => {
    const slot = el('div', { className: 'export-slot' });
    const button = el('button', {
      type: 'button',
      className: 'export-button',
      textContent: 'Export video',
      disabled: s.live,
      title: s.live ? 'still being recorded: start a new game to close it' : 'render this session to an MP4',
    });
    button.addEventListener('click', () => startExport(s.id, slot, button));
    // watch it in this tab's picture: the recorded motion, no physics (format 2)
    const play = el('button', {
      type: 'button',
      className: 'watch-button',
      textContent: 'Watch',
      disabled: !s.motion,
      title: s.motion ? 'play the recorded game in the picture' : `recorded by ${s.recorded_by} without its motion (format ${s.format}): export it instead`,
    });
    play.addEventListener('click', () => watch(s.id, (m) => slot.replaceChildren(el('span', { className: 'export-error', textContent: m }))));
    const name = el('span', { className: 'session-name', textContent: s.id, title: s.id });
    const state = s.state === 'cut' ? ' · cut short' : '';
    const meta = el('span', {
      className: 'muted small',
      textContent: s.live ? 'live' : kb(s.bytes) + state,
      title: s.state === 'cut' ? 'the server stopped while it recorded: it plays and exports up to its last frame' : '',
    });
    return el('li', { className: 'session', dataset: { id: s.id, state: s.state } }, [
      el('div', { className: 'row' }, [name, meta]), el('div', { className: 'buttons' }, [play, button]), slot]);
  }));
}

function install() {
  const panel = document.getElementById('panel');
  if (!panel) return;
  const { card, list } = buildCard();
  panel.append(card);
  const style = el('style', {
    textContent: `.sessions { list-style: none; margin: 6px 0; padding: 0; max-height: 320px; overflow-y: auto; }
.session { padding: 6px 0; border-top: 1px solid var(--line); }
.session .row .small { white-space: nowrap; }
.session-name { overflow: hidden; text-overflow: ellipsis; white-space: nowrap; font-size: 12px; }
.session .buttons { margin-top: 4px; }
.export-bar { height: 100%; width: 0; background: var(--accent); transition: width 0.3s; }
.export-download { display: block; margin-top: 4px; }
.export-error { color: #d9534f; font-size: 12px; }`,
  });
  document.head.append(style);
  refreshList(list);
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', install);
else install();
