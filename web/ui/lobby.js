// The lobby (issue 18): a "Rooms" card listing the server's rooms (each its
// own game, at /rooms/{id}/), this one marked; a link to share this room;
// a form that opens a new room and goes there. The list is the server's
// (GET /api/rooms, absolute), refreshed every few seconds.
import { api, room } from '/room.js';

const REFRESH_MS = 4000;
const MODES = [['one-player', 'One player'], ['two-player', 'Two players'], ['autoplay', 'Autoplay'], ['build', 'Build']];
const modeName = Object.fromEntries(MODES);

function el(tag, props = {}, children = []) {
  const e = Object.assign(document.createElement(tag), props);
  for (const c of children) e.append(c);
  return e;
}

function buildCard() {
  const link = el('input', { id: 'room-link', readOnly: true, value: location.origin + room.base,
    ariaLabel: 'link to this room' });
  const copy = el('button', { type: 'button', id: 'room-copy', textContent: 'Copy link' });
  const form = el('form', { id: 'new-room' }, [
    el('label', {}, ['Name ', el('input', { name: 'name', maxLength: 60, placeholder: 'e.g. Friday game' })]),
    el('label', {}, ['Mode ', el('select', { name: 'mode' },
      MODES.map(([value, text]) => el('option', { value, textContent: text })))]),
    el('div', { className: 'two' }, [
      el('label', {}, ['Levels ', el('input', { name: 'levels', type: 'number', min: 3, max: 23, value: 12 })]),
      el('label', {}, ['Seed ', el('input', { name: 'seed', type: 'number', min: 0, value: 1 })]),
    ]),
    el('div', { className: 'buttons' }, [el('button', { type: 'submit', className: 'primary', textContent: 'Open room' })]),
  ]);
  const card = el('section', { className: 'card', id: 'rooms-card' }, [
    el('h2', { textContent: 'Rooms' }),
    el('ul', { id: 'rooms', className: 'rooms' }),
    el('div', { className: 'share' }, [link, copy]),
    el('details', { id: 'new-room-box' }, [el('summary', { textContent: 'New room' }), form]),
    el('div', { id: 'rooms-msg', className: 'small muted', role: 'status' }),
  ]);
  copy.addEventListener('click', () => copyLink(link));
  form.addEventListener('submit', create);
  return card;
}

const say = (text, bad = false) => {
  const m = document.getElementById('rooms-msg');
  m.textContent = text;
  m.classList.toggle('bad', bad);
};

async function copyLink(input) {
  try {
    await navigator.clipboard.writeText(input.value);  // a secure context only
  } catch {
    input.select();
    if (!document.execCommand('copy')) return say('Select the link and copy it by hand.');
  }
  say('Link copied: whoever opens it watches and plays this room.');
}

async function create(ev) {
  ev.preventDefault();
  const f = new FormData(ev.target);
  const body = { mode: f.get('mode'), levels: Number(f.get('levels')), seed: Number(f.get('seed')) };
  if (f.get('name').trim()) body.name = f.get('name').trim();
  const button = ev.target.querySelector('button[type=submit]');
  button.disabled = true;
  say('Opening the room…');
  try {
    const made = await api('POST', '/api/rooms', body);
    location.assign(made.room.url);
  } catch (e) {
    say(e.message, true);
    button.disabled = false;
  }
}

function roomItem(r) {
  const here = r.id === room.id;
  const a = el('a', { href: r.url, textContent: r.name || r.id, className: 'room-name' });
  if (here) a.setAttribute('aria-current', 'page');
  const facts = r.starting ? 'starting…' : [modeName[r.mode] || r.mode, r.over ? 'over' : `turn ${r.turn}`,
    `${r.pictures} watching`].join(' · ');  // open pictures: a viewer is kept a while after its tab closed
  const li = el('li', { className: `room${here ? ' here' : ''}` }, [
    el('div', { className: 'row' }, [a, el('span', { className: 'small muted', textContent: here ? 'this room' : '' })]),
    el('div', { className: 'small muted', textContent: facts }),
  ]);
  li.dataset.id = r.id;
  return li;
}

async function refresh() {
  const list = document.getElementById('rooms');
  if (!list) return;
  if (!document.hidden) {
    try {
      const r = await api('GET', '/api/rooms');
      list.replaceChildren(...r.rooms.map(roomItem));
      list.dataset.max = r.max_rooms;
    } catch { /* the server banner says it */ }
  }
  setTimeout(refresh, REFRESH_MS);
}

function install() {
  const status = document.getElementById('status-card');
  if (!status) return;
  status.after(buildCard());
  refresh();
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', install);
else install();
