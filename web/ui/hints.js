// The hints card (issue 20): the room's switch, the worker's progress, a
// legend of the picture's colours, and each block's prediction for the
// picture's hover tip. The server tries every legal block in forks of the
// physics once the tower rests between turns (GET api/hints); the picture
// colours the blocks itself. Off by default (in a two-player game both
// players would see them); on while the lab is open; always on for the
// look-ahead opponent.
import { api, url } from '/room.js';

const $ = (id) => document.getElementById(id);
const byBlock = new Map();  // block -> its hint, of the tower shown now
let fetchedKey = '';        // rest key and count of the hints in byBlock
let current = { on: false };
let labTurnedOn = false;    // the lab switched them on, and switches them off again

// the hint of a block, for the tip under the pointer (undefined: none)
export function hintFor(block) {
  return current.on ? byBlock.get(block) : undefined;
}

const words = {
  clean: 'comes out clean',
  tight: 'tight: it would resist early (no penalty)',
  risky: 'risky: another block would move (no penalty)',
  falls: 'the tower would fall',
  failed: 'the robots could not do it',
};
const escapeHtml = (t) => String(t).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
export function hintLine(h) {
  const numbers = h.prediction === 'failed' ? escapeHtml(h.reason || '')
    : `peak ${h.peak_force.toFixed(2)} N · moves block ${h.moved_block} by ${(h.moved * 1000).toFixed(1)} mm`;
  return `<span class="hint-${h.prediction}">hint: ${words[h.prediction] || h.prediction}</span><br>` +
    `<span class="muted">${numbers}</span>`;
}

async function setOn(on) {
  try {
    await api('POST', url('api/hints'), { on });
  } catch (e) {
    $('hints-on').checked = current.on;
    throw e;
  }
}

// the lab shows them while it is open
export async function labWantsHints(open) {
  if (open && !current.on) {
    labTurnedOn = true;
    await setOn(true).catch(() => {});
  } else if (!open && labTurnedOn) {
    labTurnedOn = false;
    if (!current.lookahead) await setOn(false).catch(() => {});
  }
}

// from each api/state: the switch, the progress, and the hints when they changed
export function drawHints(s, toast) {
  const h = s.hints || { on: false, status: 'off' };
  current = h;
  const box = $('hints-on');
  box.checked = h.on;
  box.disabled = !!h.lookahead;
  $('hints-card').classList.toggle('on', h.on);
  $('hints-note').hidden = s.mode !== 'two-player' || !h.on;
  const progress = $('hints-progress');
  if (!h.on) progress.textContent = 'Off: turn on to have every legal block tried first, in copies of the physics.';
  else if (h.status === 'waiting') progress.textContent = `Waiting: ${h.why || 'the tower is not at rest'}`;
  else if (h.status === 'computing') progress.textContent = `Hints: ${h.tried} of ${h.total} blocks tried…`;
  else if (h.status === 'ready') progress.textContent = `Ready: ${h.total} blocks tried${h.lookahead ? ' · the look-ahead opponent chooses from them' : ''}`;
  $('hints-bar').style.width = h.total ? `${(100 * (h.tried || 0)) / h.total}%` : '0';
  const key = h.on && (h.status === 'computing' || h.status === 'ready') ? `${s.rest_key}:${h.tried}` : '';
  if (!key) {
    byBlock.clear();
    fetchedKey = '';
    drawCounts();
    return;
  }
  if (key === fetchedKey) return;
  fetchedKey = key;
  api('GET', url('api/hints')).then((r) => {
    if (fetchedKey !== key) return;  // a newer state came meanwhile
    byBlock.clear();
    if (r.rest_key !== s.rest_key) return;  // another tower than the one drawn: never shown
    for (const one of r.hints) byBlock.set(one.block, one);
    drawCounts();
  }).catch((e) => toast?.(e.message));
}

function drawCounts() {
  const n = { clean: 0, amber: 0, falls: 0, failed: 0 };
  for (const h of byBlock.values()) {
    if (h.prediction === 'clean') n.clean++;
    else if (h.prediction === 'tight' || h.prediction === 'risky') n.amber++;
    else if (h.prediction === 'falls') n.falls++;
    else n.failed++;
  }
  $('hints-clean').textContent = n.clean;
  $('hints-amber').textContent = n.amber;
  $('hints-falls').textContent = n.falls;
  $('hints-failed').textContent = n.failed;
}

$('hints-on').addEventListener('change', (ev) => {
  labTurnedOn = false;
  setOn(ev.target.checked).catch((e) => {
    const t = document.createElement('div');
    t.className = 'toast error';
    t.textContent = e.message;
    $('toasts').appendChild(t);
    setTimeout(() => t.remove(), 6000);
  });
});
