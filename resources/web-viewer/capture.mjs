// node capture.mjs ASSET CAMERA OUT.png [view-dependent|base-colour]: draws the asset from the
// camera in headless Chromium (WebGL 2 through SwiftShader, no GPU or display needed) with the
// viewer in this folder, and writes the canvas as OUT.png (RGBA, alpha the coverage), written
// to a temporary and renamed. CHROMIUM names the browser (default: chromium). Exit 1 on any
// failure, with the reason.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { serveViewer } from './server.mjs';

const [asset, camera, out, look = 'view-dependent'] = process.argv.slice(2);
if (!out || !['view-dependent', 'base-colour'].includes(look)) {
  console.error('usage: node capture.mjs ASSET CAMERA OUT.png [view-dependent|base-colour]');
  process.exit(2);
}
for (const file of [asset, camera])
  if (!fs.existsSync(file)) {
    console.error(`capture: ${file}: no such file`);
    process.exit(1);
  }

let browser = null, exited = false, finishing = false;
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'aspect-chromium-'));
// Stops the browser, and once it is gone (it writes to its profile until then) removes the
// profile and exits.
const finish = (status, message) => {
  if (finishing) return;
  finishing = true;
  if (message) console.error('capture: ' + message);
  // Chromium's helper processes may outlive it for a moment, still writing there.
  const done = (attempt = 0) => {
    try {
      fs.rmSync(profile, { recursive: true, force: true });
    } catch (error) {
      if (attempt < 50) return setTimeout(() => done(attempt + 1), 100);
      console.error(`capture: could not remove ${profile}: ${error.message}`);
    }
    process.exit(status);
  };
  if (!browser || exited) return done();
  browser.on('exit', () => done());
  killBrowser();
};
// Chromium runs in a process group of its own, helpers and all, so that all of it goes.
const killBrowser = () => {
  try {
    process.kill(-browser.pid, 'SIGKILL');
  } catch {
    browser.kill('SIGKILL');
  }
};
for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP'])
  process.on(signal, () => finish(1, `stopped by ${signal}`));


const server = await serveViewer({
  asset,
  camera,
  onResult: (body) => {
    if (!body.startsWith('data:image/png;base64,')) return finish(1, 'the viewer says: ' + body);
    const temp = `${out}.tmp${process.pid}`;
    try {
      fs.writeFileSync(temp, Buffer.from(body.slice(body.indexOf(',') + 1), 'base64'));
      fs.renameSync(temp, out);
    } catch (error) {
      fs.rmSync(temp, { force: true });
      return finish(1, `cannot write ${out}: ${error.message}`);
    }
    finish(0);
  },
});
const page = `http://127.0.0.1:${server.address().port}/index.html?asset=/asset&camera=/camera` +
             `&look=${look}&report=/result`;
const chromium = process.env.CHROMIUM || 'chromium';
browser = spawn(chromium, [
  '--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--no-first-run', `--user-data-dir=${profile}`, '--window-size=1280,1024', page,
], { stdio: ['ignore', 'ignore', 'pipe'], detached: true });
let log = '';
browser.stderr.on('data', (d) => { log = (log + d).slice(-4000); });
browser.on('error', (e) => {
  exited = true;  // it never started
  finish(1, `cannot start ${chromium}: ${e.message}`);
});
browser.on('exit', (code, signal) => {
  exited = true;
  finish(1, `${chromium} stopped (${code ?? signal}) before the picture:\n${log}`);
});
setTimeout(() => finish(1, `no picture within 180 s; ${chromium} said:\n${log}`), 180000);
