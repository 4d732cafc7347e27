// Lab mode (issue 9): the seed's kinematics, IK and planning by hand. Jog an
// arm's joints (the arm moves through its servos), read the tool pose, set a
// target pose (typed, or picked in the picture with an approach direction),
// see every closed-form IK solution and Newton-Raphson's run, preview
// solutions as ghosts, plan with RRT-Connect and execute, and show the
// collision spheres and screw axes. Everything goes through the REST API of
// the page's room; the picture is this tab's (view.js): a drag orbits its
// own camera, a click picks a target point with it.
import { api, url, withViewer } from '/room.js';
import { picture } from '/view.js';
import { labWantsHints } from '/hints.js';

const $ = (id) => document.getElementById(id);
const DEG = 180 / Math.PI;
const JOINTS = 6;

const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
const fmt = (v, d = 3) => (v === null || v === undefined ? '—' : Number(v).toFixed(d));

const lab = {
  active: false,
  arm: 'pusher',
  info: null,         // GET api/lab
  dragging: -1,       // the slider being dragged
  ik: null,           // the last IK answer
  previews: new Set(),
  plan: null,         // the plan being followed
};

function panelHtml() {
  const sliders = Array.from({ length: JOINTS }, (_, i) => `
    <div class="lab-joint">
      <label for="lab-j${i + 1}">J${i + 1}</label>
      <input type="range" id="lab-j${i + 1}" data-joint="${i + 1}" min="-3.1416" max="3.1416" step="0.001" value="0">
      <output id="lab-j${i + 1}-out">0.0°</output>
    </div>`).join('');
  return `
  <section class="card" id="lab-arm-card">
    <h2>Arm</h2>
    <div class="lab-armrow">
      <select id="lab-arm" aria-label="arm">
        <option value="pusher">Pusher (stick)</option>
        <option value="stacker">Stacker (suction cup)</option>
      </select>
      <span id="lab-arm-phase" class="phase">idle</span>
    </div>
    ${sliders}
    <div class="buttons"><button type="button" id="lab-home">Home</button></div>
    <div class="lab-pose">
      <div class="row"><span class="label">Tool xyz</span><span id="lab-tool-xyz">—</span></div>
      <div class="row"><span class="label">Tool rpy</span><span id="lab-tool-rpy">—</span></div>
      <details id="lab-matrix-box"><summary>4×4 matrix</summary><pre id="lab-matrix"></pre></details>
    </div>
  </section>
  <section class="card" id="lab-target-card">
    <h2>Target tool pose <span class="unit">(world; m, degrees)</span></h2>
    <div class="lab-six">
      <label>x <input id="lab-tx" type="number" step="0.001"></label>
      <label>y <input id="lab-ty" type="number" step="0.001"></label>
      <label>z <input id="lab-tz" type="number" step="0.001"></label>
      <label>roll <input id="lab-troll" type="number" step="0.1"></label>
      <label>pitch <input id="lab-tpitch" type="number" step="0.1"></label>
      <label>yaw <input id="lab-tyaw" type="number" step="0.1"></label>
    </div>
    <div class="lab-pickrow">
      <label>Approach
        <select id="lab-approach">
          <option value="down">from above (tool z down)</option>
          <option value="normal">into the face (against its normal)</option>
          <option value="+x">along +x</option><option value="-x">along −x</option>
          <option value="+y">along +y</option><option value="-y">along −y</option>
        </select>
      </label>
      <label>Standoff mm <input id="lab-standoff" type="number" step="1" value="20"></label>
    </div>
    <div class="buttons">
      <button type="button" id="lab-use-current">Current pose</button>
      <button type="button" id="lab-solve" class="primary">Solve IK</button>
    </div>
    <div class="small muted">or click a point on the table or a block in the picture</div>
    <div id="lab-msg" class="lab-msg" role="status" hidden></div>
  </section>
  <section class="card" id="lab-ik-card">
    <h2>IK solutions</h2>
    <div id="lab-newton" class="small muted">—</div>
    <table id="lab-rows" class="lab-rows"><thead><tr><th>#</th><th colspan="6">joints (°)</th><th></th><th></th></tr></thead><tbody></tbody></table>
  </section>
  <section class="card" id="lab-plan-card">
    <h2>Plan</h2>
    <div id="lab-plan-stats" class="small">Choose a solution's Plan or Plan+Go.</div>
  </section>
  <section class="card" id="lab-overlay-card">
    <h2>Overlays</h2>
    <label class="check"><input type="checkbox" id="lab-spheres-pusher"> Pusher collision spheres</label>
    <label class="check"><input type="checkbox" id="lab-spheres-stacker"> Stacker collision spheres</label>
    <label class="check"><input type="checkbox" id="lab-axes-pusher"> Pusher screw axes</label>
    <label class="check"><input type="checkbox" id="lab-axes-stacker"> Stacker screw axes</label>
    <label class="check"><input type="checkbox" id="lab-trace" checked> Planned tool trace</label>
  </section>`;
}

function say(message, kind = 'error') {
  const el = $('lab-msg');
  el.hidden = !message;
  el.className = `lab-msg ${kind}`;
  el.textContent = message || '';
}

function armInfo() { return lab.info?.arms?.find((a) => a.name === lab.arm); }

// the panel from GET api/lab
function renderInfo() {
  const a = armInfo();
  if (!a) return;
  a.joints.forEach((q, i) => {
    const s = $(`lab-j${i + 1}`);
    if (lab.dragging !== i) {
      s.min = Math.max(a.limits[i][0], -2 * Math.PI).toFixed(4);
      s.max = Math.min(a.limits[i][1], 2 * Math.PI).toFixed(4);
      s.value = q;
      $(`lab-j${i + 1}-out`).textContent = `${(q * DEG).toFixed(1)}°`;
    }
  });
  const p = a.tool_pose;
  $('lab-tool-xyz').textContent = p.position.map((v) => (v * 1000).toFixed(1)).join(', ') + ' mm';
  $('lab-tool-rpy').textContent = p.rpy.map((v) => (v * DEG).toFixed(1)).join(', ') + '°';
  $('lab-matrix').textContent = p.matrix.map((r) => r.map((v) => v.toFixed(4).padStart(8)).join(' ')).join('\n');
  const phase = lab.info.moving ? 'moving' : lab.info.busy ? 'turn under way' : 'idle';
  $('lab-arm-phase').textContent = phase;
  $('lab-arm-phase').classList.toggle('active', phase !== 'idle');
}

async function poll() {
  if (lab.active) {
    try { lab.info = await api('GET', url('api/lab')); renderInfo(); } catch { /* restarting */ }
  }
  setTimeout(poll, lab.active ? 250 : 1000);
}

async function jog(joint, value) {
  try {
    await api('POST', url('api/lab/jog'), { arm: lab.arm, joint, value });
    say('');
  } catch (e) { say(e.message); }
}

function targetPose() {
  const n = (id) => Number($(id).value);
  const pos = [n('lab-tx'), n('lab-ty'), n('lab-tz')];
  const rpy = [n('lab-troll') / DEG, n('lab-tpitch') / DEG, n('lab-tyaw') / DEG];
  return { position: pos, rpy };
}
function setTarget(position, rpy) {
  ['lab-tx', 'lab-ty', 'lab-tz'].forEach((id, i) => { $(id).value = position[i].toFixed(4); });
  ['lab-troll', 'lab-tpitch', 'lab-tyaw'].forEach((id, i) => { $(id).value = (rpy[i] * DEG).toFixed(2); });
}

// R = Rz(yaw) Ry(pitch) Rx(roll) from its columns; rpy as the server reads it
function rpyOf(x, y, z) {
  const R = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
  const pitch = Math.asin(Math.max(-1, Math.min(1, -R[2][0])));
  return [Math.atan2(R[2][1], R[2][2]), pitch, Math.atan2(R[1][0], R[0][0])];
}
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => { const l = Math.hypot(...a); return a.map((v) => v / l); };

// a tool pose whose z (the approach) points along `dir`, tip `standoff` short of `point`
function approachPose(point, dir, standoff) {
  const z = norm(dir);
  const hint = Math.abs(z[2]) > 0.9 ? [1, 0, 0] : [0, 0, 1];
  const x = norm(cross(cross(z, hint), z));  // hint - (hint . z) z
  const y = cross(z, x);
  const p = point.map((v, i) => v - standoff * z[i]);
  return { position: p, rpy: rpyOf(x, y, z) };
}

function approachDir(hit) {
  const a = $('lab-approach').value;
  if (a === 'normal') return hit.normal.map((v) => -v);
  return { down: [0, 0, -1], '+x': [1, 0, 0], '-x': [-1, 0, 0], '+y': [0, 1, 0], '-y': [0, -1, 0] }[a];
}

async function pickAt([x, y]) {
  try {
    // the size of the picture clicked: while a resized stream re-opens it is not the stream's yet
    const img = document.getElementById('view');
    const q = `x=${x.toFixed(1)}&y=${y.toFixed(1)}&width=${img.naturalWidth}&height=${img.naturalHeight}`;
    const hit = await withViewer((id) => api('GET', url(`api/lab/pick?${q}&viewer=${encodeURIComponent(id)}`)));
    if (!hit.on) return say('Nothing there: click on the table or a block.');
    const pose = approachPose(hit.point, approachDir(hit), Number($('lab-standoff').value) / 1000);
    setTarget(pose.position, pose.rpy);
    say(`Target on ${hit.on === 'block' ? `block ${hit.block}` : 'the table'} at ${hit.point.map((v) => (v * 1000).toFixed(0)).join(', ')} mm`, 'info');
    await solve();
  } catch (e) { say(e.message); }
}

async function solve() {
  const tbody = $('lab-rows').querySelector('tbody');
  try {
    lab.ik = await api('POST', url('api/ik'), { arm: lab.arm, pose: targetPose() });
    // an earlier error is cleared; what the click picked stays in view
    if ($('lab-msg').classList.contains('error')) say('');
  } catch (e) {
    lab.ik = null;
    tbody.innerHTML = '';
    const nw = e.data?.newton;
    $('lab-newton').textContent = nw ? `Newton-Raphson: ${nw.converged ? 'converged' : 'did not converge'} after ${nw.iterations} iterations (${nw.restarts} restarts), ${fmt(nw.microseconds, 0)} µs` : '';
    return say(e.message);
  }
  const ik = lab.ik;
  const nw = ik.newton;
  $('lab-newton').innerHTML = `Closed form: ${ik.solutions.length} solution${ik.solutions.length === 1 ? '' : 's'} in ${fmt(ik.closed_form_microseconds, 0)} µs.<br>` +
    `Newton-Raphson from the current joints: ${nw.converged ? 'converged' : 'did not converge'}, ${nw.iterations} iterations` +
    `${nw.restarts ? ` (${nw.restarts} restarts)` : ''}, error ${Number(nw.error).toExponential(1)}, ${fmt(nw.microseconds, 0)} µs`;
  tbody.innerHTML = ik.solutions.map((s, k) => {
    const flags = [s.singular ? '<span class="flag sing" title="singular">singular</span>' : '',
      s.in_limits ? '' : '<span class="flag bad">out of limits</span>',
      s.collision_free ? '' : `<span class="flag bad" title="${esc(s.collision || '')}">collides</span>`,
      ik.nearest === k ? '<span class="flag near">nearest</span>' : ''].join('');
    return `<tr data-k="${k}" class="${s.collision_free && s.in_limits ? '' : 'blocked'}">
      <td>${k + 1}</td>${s.joints.map((q) => `<td>${(q * DEG).toFixed(1)}</td>`).join('')}
      <td class="flags">${flags}</td>
      <td class="acts"><button type="button" class="lab-preview" data-k="${k}" aria-pressed="false">Preview</button>
      <button type="button" class="lab-plan" data-k="${k}">Plan</button>
      <button type="button" class="lab-plan-exec" data-k="${k}">Plan+Go</button></td></tr>`;
  }).join('');
  lab.previews.clear();
  await sendGhosts();
}

async function sendGhosts() {
  const ghosts = [...lab.previews].map((k) => ({ arm: lab.arm, joints: lab.ik.solutions[k].joints }));
  try { await api('POST', url('api/lab/overlays'), { ghosts }); } catch (e) { say(e.message); }
}

async function planTo(k, execute) {
  const s = lab.ik?.solutions[k];
  if (!s) return;
  $('lab-plan-stats').textContent = 'Planning…';
  try {
    const r = await api('POST', url('api/plan'), { arm: lab.arm, goal: { joints: s.joints }, execute });
    lab.plan = r.plan;
    if ($('lab-trace').checked) await api('POST', url('api/lab/overlays'), { trace: r.plan });
    followPlan(r.plan);
  } catch (e) { $('lab-plan-stats').textContent = e.message; say(e.message); }
}

async function followPlan(id) {
  let job;
  try { job = await api('GET', url(`api/plans/${id}`)); } catch (e) { return say(e.message); }
  if (id !== lab.plan) return;
  const el = $('lab-plan-stats');
  if (job.status !== 'done' || (job.execute && job.execution === 'pending')) {
    el.textContent = `Plan ${id}: ${job.status}…`;
    return setTimeout(() => followPlan(id), 150);
  }
  const r = job.result, st = r.stats;
  let html = `<div class="plan-status ${r.ok ? 'ok' : 'bad'}">Plan ${id}: ${esc(r.message)}</div>`;
  html += `<table class="kv"><tr><td>RRT-Connect iterations</td><td>${st.iterations}</td></tr>
    <tr><td>tree sizes (start / goal)</td><td>${st.start_tree_nodes} / ${st.goal_tree_nodes}</td></tr>
    <tr><td>collision checks</td><td>${st.collision_checks}</td></tr>
    <tr><td>planning time</td><td>${fmt(st.planning_ms, 1)} ms</td></tr>`;
  if (r.ok) html += `<tr><td>waypoints (raw / shortcut)</td><td>${st.raw_waypoints} / ${st.waypoints}</td></tr>
    <tr><td>length</td><td>${fmt(r.length, 3)} rad</td></tr><tr><td>duration</td><td>${fmt(r.duration, 2)} s</td></tr>`;
  html += '</table>';
  if (job.execute) html += `<div class="exec ${job.execution}">Execution: ${esc(job.execution)}${job.execution_message ? ` — ${esc(job.execution_message)}` : ''}</div>`;
  el.innerHTML = html;
  if (!r.ok) say(r.message);
  else if (job.execution === 'refused') say(job.execution_message);
}

async function overlays() {
  try {
    await api('POST', url('api/lab/overlays'), {
      spheres: { pusher: $('lab-spheres-pusher').checked, stacker: $('lab-spheres-stacker').checked },
      screw_axes: { pusher: $('lab-axes-pusher').checked, stacker: $('lab-axes-stacker').checked },
      trace: $('lab-trace').checked ? (lab.plan || true) : false,
    });
  } catch (e) { say(e.message); }
}

function setMode(mode) {
  lab.active = mode === 'lab';
  document.body.classList.toggle('lab-mode', lab.active);
  $('mode-game').setAttribute('aria-pressed', String(!lab.active));
  $('mode-lab').setAttribute('aria-pressed', String(lab.active));
  $('lab-panel').hidden = !lab.active;
  picture.onPick = lab.active ? pickAt : null;
  labWantsHints(lab.active);  // the lab always shows them
  history.replaceState(null, '', lab.active ? '#lab' : '#');
}

function init() {
  const panel = $('lab-panel');
  panel.innerHTML = panelHtml();

  $('mode-game').addEventListener('click', async () => {
    if (!lab.active) return;
    setMode('game');
    // the overlays are the server's, seen by every viewer: leaving the lab takes them away
    for (const id of ['lab-spheres-pusher', 'lab-spheres-stacker', 'lab-axes-pusher', 'lab-axes-stacker']) $(id).checked = false;
    lab.previews.clear();
    document.querySelectorAll('.lab-preview').forEach((b) => b.setAttribute('aria-pressed', 'false'));
    await api('POST', url('api/lab/overlays'), { spheres: false, screw_axes: false, ghosts: [], trace: false }).catch(() => {});
  });
  $('mode-lab').addEventListener('click', () => setMode('lab'));
  $('lab-arm').addEventListener('change', async (ev) => {
    lab.arm = ev.target.value;
    lab.previews.clear();
    lab.ik = null;
    $('lab-rows').querySelector('tbody').innerHTML = '';
    await api('POST', url('api/lab/overlays'), { ghosts: [] }).catch(() => {});
    renderInfo();
  });
  for (let i = 0; i < JOINTS; ++i) {
    const s = $(`lab-j${i + 1}`);
    s.addEventListener('input', () => {
      lab.dragging = i;
      $(`lab-j${i + 1}-out`).textContent = `${(Number(s.value) * DEG).toFixed(1)}°`;
    });
    s.addEventListener('change', async () => {
      await jog(i + 1, Number(s.value));
      lab.dragging = -1;
    });
  }
  $('lab-home').addEventListener('click', async () => {
    const a = armInfo();
    if (!a) return;
    try { await api('POST', url('api/lab/jog'), { arm: lab.arm, joints: a.home }); say(''); } catch (e) { say(e.message); }
  });
  $('lab-use-current').addEventListener('click', () => {
    const a = armInfo();
    if (a) setTarget(a.tool_pose.position, a.tool_pose.rpy);
  });
  $('lab-solve').addEventListener('click', solve);
  $('lab-rows').addEventListener('click', async (ev) => {
    const b = ev.target.closest('button');
    if (!b) return;
    const k = Number(b.dataset.k);
    if (b.classList.contains('lab-preview')) {
      if (lab.previews.has(k)) lab.previews.delete(k); else lab.previews.add(k);
      b.setAttribute('aria-pressed', String(lab.previews.has(k)));
      await sendGhosts();
    } else if (b.classList.contains('lab-plan')) planTo(k, false);
    else if (b.classList.contains('lab-plan-exec')) planTo(k, true);
  });
  for (const id of ['lab-spheres-pusher', 'lab-spheres-stacker', 'lab-axes-pusher', 'lab-axes-stacker', 'lab-trace'])
    $(id).addEventListener('change', overlays);
  setMode(location.hash === '#lab' ? 'lab' : 'game');
  poll();
}

init();
