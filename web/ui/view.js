// The live picture of this tab (issue 18): its own MJPEG stream, at the size
// of the element it fills (re-opened when that changes much), and this tab's
// own camera: a drag orbits, the wheel (or a pinch) zooms, a click or a tap
// selects a block, hovering names it. "Reset view" goes back to the room's
// view; "Follow" shows what another viewer (a presenter) sees.
import { api, url, viewer, newViewer, withViewer, onViewer, noteViewer, seenCamera, picturePixel, orbitFrom,
  isRoomGone } from '/room.js';
import { hintFor, hintLine } from '/hints.js';

// the server renders at most 1920x1080 and 1280x720 pixels of area (it would
// shrink a bigger ask itself, but per side first, which bends the aspect)
const MAX_WIDTH = 1920, MAX_HEIGHT = 1080, MAX_PIXELS = 1280 * 720;
const MAX_PIXEL_RATIO = 2;      // a sharper picture than this costs the server more than it shows
const RESIZE_SLACK = 0.1;       // the box may change this much before the stream is re-opened
const RESIZE_DEBOUNCE_MS = 400;
const VIEWERS_POLL_MS = 4000;   // the Follow list, and whether the server still knows this viewer
const STREAM_RETRY_MS = 3000;
const DRAG_SLOP = { mouse: 4, pen: 6, touch: 10 };  // px a press may move and still be a click
const ZOOM = { min: 0.4, max: 3.0, step: 1.1 };

// another mode may take the picture's clicks: lab mode picks target points
// with them (onPick(pixel) instead of selecting a block, and no hover tips)
export const picture = { onPick: null, camera: () => null };

export function installView({ toast, banner, defaultCamera }) {
  const view = document.getElementById('view');
  const tip = document.getElementById('tip');
  const stage = document.getElementById('stage');
  if (matchMedia('(pointer: coarse)').matches)
    document.getElementById('hint').textContent = 'Tap a block to take it · drag to orbit · pinch to zoom';
  let asked = null;  // the CSS box the open stream was sized for
  let viewers = [];  // the last GET api/viewers

  // the stream's size: the element's box in device pixels, within the server's caps, same aspect
  function wantedSize() {
    const r = view.getBoundingClientRect();
    const ratio = Math.min(window.devicePixelRatio || 1, MAX_PIXEL_RATIO);
    let w = r.width * ratio, h = r.height * ratio;
    const k = Math.min(1, MAX_WIDTH / w, MAX_HEIGHT / h, Math.sqrt(MAX_PIXELS / (w * h)));
    w = Math.round(w * k); h = Math.round(h * k);
    return { width: w, height: h, cssWidth: r.width, cssHeight: r.height };
  }
  function openStream() {
    clearTimeout(streamRetry);
    if (!viewer.id || isRoomGone()) return;
    const s = wantedSize();
    if (!(s.width > 0 && s.height > 0)) return;  // not laid out (hidden)
    asked = s;
    view.dataset.viewer = viewer.id;
    view.src = url(`stream.mjpg?viewer=${encodeURIComponent(viewer.id)}&width=${s.width}&height=${s.height}`);
  }
  // a new viewer (the first, or one made because the server forgot the
  // last): its stream, and the view the last one had of its own
  let ownView = null;  // this tab's own camera, kept across new viewers
  onViewer(() => {
    openStream();
    drawFollow();
    if (ownView) {
      const { azimuth, elevation, distance, target } = ownView;
      moveCamera({ azimuth, elevation, distance, target });
    }
  });

  // the box resized by more than the slack: the stream again at its new size
  const resized = () => {
    if (!asked) return Boolean(viewer.id);  // (it was not laid out when its stream was due)
    const r = view.getBoundingClientRect();
    const off = (now, then) => Math.abs(now - then) > RESIZE_SLACK * then;
    return off(r.width, asked.cssWidth) || off(r.height, asked.cssHeight);
  };
  let resizeTimer = null;
  new ResizeObserver(() => {
    if (!resized()) return;
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => { if (resized()) openStream(); }, RESIZE_DEBOUNCE_MS);
  }).observe(view);

  // a refused or broken stream says so and is retried, with a new viewer
  // when the server has forgotten this one
  let streamRetry = null;
  async function retryStream() {
    const known = await checkViewer();
    if (known === true) openStream();
    else if (known === null && !isRoomGone()) streamRetry = setTimeout(retryStream, STREAM_RETRY_MS);
    // (false: a new viewer is on its way, and opens its own stream)
  }
  view.addEventListener('error', () => {
    if (isRoomGone() || !view.getAttribute('src')) return;
    banner('stream-banner', 'The live picture is not available (the server may be busy with other viewers). Retrying…');
    clearTimeout(streamRetry);
    streamRetry = setTimeout(retryStream, STREAM_RETRY_MS);
  });
  view.addEventListener('load', () => banner('stream-banner', null));

  // is this tab's viewer still known? true; false when not (a new one is
  // being made, which opens its stream); null when the server did not say
  async function checkViewer() {
    try {
      const r = await fetch(url('api/viewers'));
      if (!r.ok) return null;
      viewers = (await r.json()).viewers;
    } catch { return null; }
    const me = viewers.find((v) => v.id === viewer.id);
    if (!me) { newViewer().catch(() => {}); return false; }
    noteViewer(me);
    drawFollow();
    return true;
  }
  // after the server was away: it may have restarted, and handed this id to
  // another tab since, so this tab takes a new one
  function renewViewer() { newViewer().catch(() => {}); }
  async function pollViewers() {
    if (!document.hidden && viewer.id && !isRoomGone()) await checkViewer();
    if (!isRoomGone()) setTimeout(pollViewers, VIEWERS_POLL_MS);
  }

  // camera moves, one request in flight, the latest wins
  let cameraPending = null, cameraBusy = false;
  async function moveCamera(body) {
    cameraPending = body;
    if (cameraBusy) return;
    cameraBusy = true;
    while (cameraPending) {
      const b = cameraPending; cameraPending = null;
      try {
        const cam = await withViewer((id) => api('POST', url('api/camera'), { viewer: id, ...b }));
        const { viewer: info, ...camera } = cam;
        noteViewer(info, camera);
        ownView = viewer.own ? { ...camera } : null;
        drawFollow();
      } catch (e) { toast(e.message); }
    }
    cameraBusy = false;
  }
  const seen = () => seenCamera(viewers, defaultCamera());
  // the same, asked of the server when the page knows none yet (its first state is not in)
  const seenNow = async () => seen() ?? (await api('GET', url('api/state')).catch(() => ({}))).camera;

  // pointers: one drags (orbit) or clicks (select); two pinch (zoom)
  const pointers = new Map();
  let drag = null, pinch = null;
  view.addEventListener('pointerdown', (ev) => {
    if (ev.pointerType === 'mouse' && ev.button !== 0) return;
    ev.preventDefault();
    view.setPointerCapture(ev.pointerId);
    pointers.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
    tip.hidden = true;
    if (pointers.size === 1) {
      const d = drag = { id: ev.pointerId, x: ev.clientX, y: ev.clientY, moved: false,
        slop: DRAG_SLOP[ev.pointerType] ?? 4, camera: null };
      seenNow().then((c) => { if (c) d.camera = { ...c }; });
    } else if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const p = pinch = { span: Math.hypot(a.x - b.x, a.y - b.y), distance: null };
      seenNow().then((c) => { p.distance = c?.distance; });
      if (drag) drag.moved = true;  // a pinch is never a click
    }
  });
  view.addEventListener('pointermove', (ev) => {
    if (!pointers.has(ev.pointerId)) { if (ev.pointerType === 'mouse' && !picture.onPick) hover(ev); return; }
    pointers.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
    if (pinch && pointers.size >= 2) {
      const [a, b] = [...pointers.values()];
      const span = Math.hypot(a.x - b.x, a.y - b.y);
      if (pinch.distance && span > 0) moveCamera({ distance: clampZoom(pinch.distance * (pinch.span / span)) });
      return;
    }
    if (!drag || drag.id !== ev.pointerId || pinch) return;
    const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
    if (!drag.moved && Math.hypot(dx, dy) > drag.slop) { drag.moved = true; view.classList.add('dragging'); }
    if (drag.moved && drag.camera) moveCamera(orbitFrom(drag.camera, dx, dy));
  });
  const release = (ev) => {
    if (!pointers.delete(ev.pointerId)) return;
    if (pinch && pointers.size < 2) {  // a pinch ends the gesture: the finger left does not orbit
      pinch = null;
      drag = null;
      view.classList.remove('dragging');
      return;
    }
    if (!drag || drag.id !== ev.pointerId) return;
    const wasDrag = drag.moved;
    drag = null;
    view.classList.remove('dragging');
    if (!wasDrag && ev.type === 'pointerup') select(ev);
  };
  view.addEventListener('pointerup', release);
  view.addEventListener('pointercancel', release);

  const clampZoom = (d) => Math.max(ZOOM.min, Math.min(ZOOM.max, d));
  view.addEventListener('wheel', async (ev) => {
    ev.preventDefault();
    const c = await seenNow(); if (!c) return;
    // (kept in the object seen: the next notch zooms on from here before the answer is in)
    c.distance = clampZoom(c.distance * (ev.deltaY > 0 ? ZOOM.step : 1 / ZOOM.step));
    moveCamera({ distance: c.distance });
  }, { passive: false });

  async function select(ev) {
    const px = picturePixel(view, ev.clientX, ev.clientY);
    if (!px) return;
    if (picture.onPick) return picture.onPick(px);
    try {
      // the size of the picture clicked: while a resized stream re-opens it is not the stream's yet
      const size = [view.naturalWidth, view.naturalHeight];
      const r = await withViewer((id) => api('POST', url('api/select'), { pixel: px, viewer: id, size }));
      toast(r.queued ? `Block ${r.block} is next: the pusher starts on it once the stacker has the block in play`
                     : `Block ${r.block}: the robots are on it`, 'info');
    } catch (e) { toast(e.message); }
  }

  // hover: which block, and may it be taken
  let hoverTimer = null;
  function hover(ev) {
    clearTimeout(hoverTimer);
    hoverTimer = setTimeout(async () => {
      const px = picturePixel(view, ev.clientX, ev.clientY);
      if (!px || !viewer.id) { tip.hidden = true; return; }
      try {
        const q = `x=${px[0].toFixed(1)}&y=${px[1].toFixed(1)}&width=${view.naturalWidth}&height=${view.naturalHeight}`;
        const p = await withViewer((id) => api('GET', url(`api/pick?${q}&viewer=${encodeURIComponent(id)}`)));
        if (p.block === null) { tip.hidden = true; return; }
        const where = p.level === null || p.level === undefined ? 'in play' : `level ${p.level}, slot ${p.slot}`;
        const hint = p.legal ? hintFor(p.block) : undefined;
        tip.innerHTML = `<b>Block ${p.block}</b> · ${where}<br>` +
          (p.legal ? '<span class="ok">may be taken: click</span>' : `<span class="no">${escapeHtml(p.why_not || 'may not be taken')}</span>`) +
          (hint ? `<br>${hintLine(hint)}` : '');
        const r = stage.getBoundingClientRect();
        tip.style.left = `${ev.clientX - r.left}px`;
        tip.style.top = `${ev.clientY - r.top}px`;
        tip.hidden = false;
      } catch { tip.hidden = true; }
    }, 60);
  }
  view.addEventListener('pointerleave', () => { tip.hidden = true; });

  // Reset view, Follow
  const follow = document.getElementById('view-follow');
  let ownBeforeFollow = null;  // the own camera to go back to when following stops
  document.getElementById('view-reset').addEventListener('click', () => {
    ownBeforeFollow = null;
    moveCamera({ reset: true });
  });
  follow.addEventListener('change', () => {
    const leader = follow.value;
    if (leader) {
      if (viewer.own && viewer.camera) ownBeforeFollow = { ...viewer.camera };
      moveCamera({ follow: leader });
    } else if (ownBeforeFollow) {
      const { azimuth, elevation, distance, target } = ownBeforeFollow;
      ownBeforeFollow = null;
      moveCamera({ azimuth, elevation, distance, target });
    } else {
      moveCamera({ reset: true });
    }
  });
  function drawFollow() {
    document.getElementById('view-id').textContent = viewer.id ? `you are ${viewer.id}` : '';
    const others = viewers.filter((v) => v.id !== viewer.id && (v.streams > 0 || v.id === viewer.follows));
    const key = JSON.stringify([viewer.follows, others.map((v) => [v.id, v.own_camera, v.follows])]);
    if (follow.dataset.key === key) return;
    follow.dataset.key = key;
    const option = (value, text) => Object.assign(document.createElement('option'), { value, textContent: text });
    follow.replaceChildren(option('', 'none (own view)'), ...others.map((v) => option(v.id,
      `${v.id}${v.own_camera ? ' · own view' : v.follows ? ` · follows ${v.follows}` : ' · room view'}`)));
    follow.value = viewer.follows || '';
  }

  picture.camera = seen;
  newViewer().catch((e) => banner('stream-banner', `No live picture: ${e.message}`));
  setTimeout(pollViewers, 1000);
  return { renewViewer, camera: seen };
}

function escapeHtml(s) { return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c])); }
