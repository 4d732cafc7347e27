// What the browser tests share: a real `jenga serve` on a free port, and the
// pixels of a picture where a block is seen (through /api/pick).
import { spawn } from 'node:child_process';

export const BIN = process.env.JENGA_BIN || 'build/jenga';
export const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

// starts `jenga serve --port PORT ...args` (0: any free port); resolves to
// { server, base } once it serves
export function startServer(args, port = 0) {
  const server = spawn(BIN, ['serve', '--port', String(port), ...args], { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving on (http:\/\/[0-9.]+:\d+)/);
      if (m) resolve({ server, base: m[1] });
    });
    server.on('exit', (code) => reject(new Error(`jenga serve exited with ${code}`)));
  });
}

// pixels of the picture `pic` ({viewer, width, height}) where block `id` is
// seen, on a grid over the middle third (where the default camera puts the tower)
export async function pixelsOf(base, id, pic) {
  const points = [];
  for (let y = 2; y < pic.height; y += 6)
    for (let x = Math.floor(pic.width / 3); x < (2 * pic.width) / 3; x += 6) points.push([x, y]);
  const hits = [];
  for (let i = 0; i < points.length; i += 6) {
    const batch = points.slice(i, i + 6);
    const picks = await Promise.all(batch.map(([x, y]) =>
      fetch(`${base}/api/pick?x=${x}&y=${y}&viewer=${pic.viewer}`).then((r) => r.json())));
    picks.forEach((p, k) => { if (p.block === id) hits.push(batch[k]); });
  }
  return hits;
}
