// The room this page shows and this tab as one of its viewers (issue 18).
// The page is served at / (the default room "main") and at /rooms/{id}/;
// every per-room call goes under that base, the server-wide ones (/api/rooms,
// /api/sessions, /api/exports) stay absolute. A viewer is this tab's own
// picture stream, camera and clicks: made on load, made again when the
// server has forgotten it (a restart, or an idle reap).
const match = location.pathname.match(/^\/rooms\/([a-z0-9][a-z0-9-]{0,39})(\/|$)/);
export const room = { id: match ? match[1] : 'main', base: match ? `/rooms/${match[1]}/` : '/' };

// a per-room URL: url('api/state') is /rooms/{id}/api/state (or /api/state)
export const url = (path) => room.base + path;

// this tab's viewer: id, and what it sees (own camera, follows whom)
export const viewer = { id: null, own: false, follows: null, camera: null };
const changes = new EventTarget();
// 'viewer' when a (new) id is there: the stream must be opened with it;
// 'gone' when the room itself is not on the server
export const onViewer = (fn) => changes.addEventListener('viewer', () => fn(viewer.id));
export const onRoomGone = (fn) => changes.addEventListener('gone', (ev) => fn(ev.detail));

// a fetch that answers JSON or throws an Error whose message is for people:
// the server's own words when it sent an error (code, status and the body
// ride along), else what went wrong
export async function api(method, path, body) {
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
    const msg = data?.error?.message || `The server answered ${res.status} ${res.statusText}`.trim();
    const err = new Error(msg.charAt(0).toUpperCase() + msg.slice(1));
    err.code = data?.error?.code;
    err.status = res.status;
    err.data = data;
    if (err.code === 'unknown_room') roomGone(err.message);
    throw err;
  }
  return data;
}

let gone = false;
// the room is not on the server: say so once, to whoever listens
export function roomGone(message) {
  if (gone) return;
  gone = true;
  changes.dispatchEvent(new CustomEvent('gone', { detail: message }));
}
export const isRoomGone = () => gone;

let making = null;
// a new viewer id (one request at a time, however many callers ask)
export function newViewer() {
  if (!making) {
    making = (async () => {
      try {
        const v = await api('POST', url('api/viewers'), {});
        Object.assign(viewer, { id: v.viewer, own: false, follows: null, camera: null });
        changes.dispatchEvent(new Event('viewer'));
        return v.viewer;
      } finally {
        making = null;
      }
    })();
  }
  return making;
}

// fn(id) with this tab's viewer id; when the server does not know the id any
// more, once again with a new one
export async function withViewer(fn) {
  const id = viewer.id ?? (await newViewer());
  try {
    return await fn(id);
  } catch (e) {
    if (e.code !== 'unknown_viewer' || !e.message.includes(`'${id}'`)) throw e;
    return fn(viewer.id === id ? await newViewer() : viewer.id);
  }
}

// keeps what the viewer sees from a camera answer or a viewers list entry
export function noteViewer(info, camera) {
  if (!info || info.id !== viewer.id) return;
  viewer.own = info.own_camera;
  viewer.follows = info.follows;
  if (camera) viewer.camera = camera;
  else if (info.camera) viewer.camera = info.camera;
}

// what this tab sees: the viewer's own camera, the one of whom it follows
// (from a GET api/viewers list, else as the follow's answer said), else the
// room's default view (the state's)
export function seenCamera(viewers, defaultCamera) {
  if (viewer.own && viewer.camera) return viewer.camera;
  if (!viewer.follows) return defaultCamera ?? viewer.camera;
  const byId = new Map((viewers || []).map((v) => [v.id, v]));
  let v = byId.get(viewer.follows);
  for (let hops = 0; v && hops < 16; ++hops) {
    if (v.own_camera && v.camera) return v.camera;
    if (!v.follows) return defaultCamera ?? viewer.camera;
    v = byId.get(v.follows);
  }
  return viewer.camera ?? defaultCamera;
}

// the picture fills its box (object-fit: cover, centred): the pixel of the
// picture under a client point, or null outside it or before the first frame
export function picturePixel(img, clientX, clientY) {
  const w = img.naturalWidth, h = img.naturalHeight;
  if (!w || !h) return null;
  const r = img.getBoundingClientRect();
  const s = Math.max(r.width / w, r.height / h);
  const x = (clientX - r.left - (r.width - w * s) / 2) / s;
  const y = (clientY - r.top - (r.height - h * s) / 2) / s;
  if (x < 0 || y < 0 || x >= w || y >= h) return null;
  return [x, y];
}

// an orbit drag's step: azimuth wraps, elevation stays between the floor and
// the zenith (what the server accepts, with a margin)
export function orbitFrom(start, dx, dy) {
  let az = start.azimuth - dx * 0.008;
  az = Math.atan2(Math.sin(az), Math.cos(az));
  return { azimuth: az, elevation: Math.max(-0.2, Math.min(1.45, start.elevation + dy * 0.006)) };
}
