// Opens a loadplan view page in headless Chromium over the DevTools protocol and reports
// what it shows at given times, for tests/cli_view.rs. No npm packages: Node's own
// WebSocket (Node 22, or Node 20 with --experimental-websocket).
//
//   node tests/view_browser.mjs PAGE OUT_DIR T1 [T2 ...]
//
// Each T is a time in seconds, or a time and a geometry: 1.5&show=checked. Opens
// PAGE#t=T1, then sets the address to #t=T2 and so on; at each time writes
// OUT_DIR/view-K.png (K from 1) and records the page's state (time, clearance readout,
// colliding pairs) and the canvas scaled to 192 x 108 RGB pixels. Writes one JSON object
// to OUT_DIR/seen.json (a file, not stdout: process.exit can cut a pipe's last chunks):
// { errors: [...], warnings: [...], shots: [{ t, state, text, value, probe, png }] }.
// CHROMIUM names the browser (default /usr/bin/chromium).
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [page, outDir, ...times] = process.argv.slice(2);
const errors = [];
const warnings = [];
if (!page || !outDir || times.length === 0) {
  console.error('usage: node view_browser.mjs PAGE OUT_DIR T1 [T2 ...]');
  process.exit(2);
}
if (typeof WebSocket === 'undefined') {
  console.error('this Node.js has no WebSocket: use Node 22, or Node 20 with --experimental-websocket');
  process.exit(2);
}
const profile = mkdtempSync(join(tmpdir(), 'loadplan-chromium-'));
const browser = spawn(process.env.CHROMIUM || '/usr/bin/chromium', [
  '--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  // WebGL without a GPU: ANGLE on SwiftShader, which Chromium asks to be named.
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  `--user-data-dir=${profile}`, '--remote-debugging-port=0', '--window-size=1280,720',
  'about:blank',
], { stdio: ['ignore', 'ignore', 'pipe'] });

// Ends the browser, then removes its profile (once it has stopped writing there).
function finish(code) {
  const done = () => {
    try {
      rmSync(profile, { recursive: true, force: true, maxRetries: 10, retryDelay: 100 });
    } catch (e) {
      console.error(`note: ${profile} left behind: ${e.message}`);
    }
    process.exit(code);
  };
  if (browser.exitCode !== null || browser.signalCode !== null) done();
  browser.on('exit', done);
  browser.kill('SIGKILL');
}
const fail = (message) => {
  console.error(message);
  if (errors.length) console.error(`console errors:\n${errors.join('\n')}`);
  finish(1);
};
setTimeout(() => fail('timed out after 120 s'), 120_000).unref();

const endpoint = await new Promise((res, rej) => {
  let text = '';
  browser.stderr.on('data', (d) => {
    text += d;
    const m = /DevTools listening on (ws:\/\/\S+)/.exec(text);
    if (m) res(m[1]);
  });
  browser.on('exit', (code) => rej(new Error(`chromium exited (${code}): ${text}`)));
}).catch((e) => fail(e.message));

const socket = new WebSocket(endpoint);
await new Promise((res, rej) => {
  socket.onopen = res;
  socket.onerror = () => rej(new Error('cannot connect to chromium'));
}).catch((e) => fail(e.message));

let nextId = 0;
const pending = new Map();
socket.onmessage = (message) => {
  const m = JSON.parse(message.data);
  if (m.id !== undefined && pending.has(m.id)) {
    const { res, rej } = pending.get(m.id);
    pending.delete(m.id);
    if (m.error) rej(new Error(JSON.stringify(m.error)));
    else res(m.result);
    return;
  }
  const p = m.params || {};
  if (m.method === 'Runtime.exceptionThrown') {
    errors.push(p.exceptionDetails.exception?.description || p.exceptionDetails.text);
  } else if (m.method === 'Runtime.consoleAPICalled') {
    const text = p.args.map((a) => a.value ?? a.description ?? '').join(' ');
    if (p.type === 'error' || p.type === 'assert') errors.push(text);
    else if (p.type === 'warning') warnings.push(text);
  } else if (m.method === 'Log.entryAdded') {
    if (p.entry.level === 'error') errors.push(`${p.entry.source}: ${p.entry.text}`);
    else if (p.entry.level === 'warning') warnings.push(`${p.entry.source}: ${p.entry.text}`);
  }
};
let session;
function send(method, params = {}) {
  return new Promise((res, rej) => {
    const id = ++nextId;
    pending.set(id, { res, rej });
    socket.send(JSON.stringify({ id, method, params, sessionId: session }));
  });
}
async function evaluate(expression) {
  const r = await send('Runtime.evaluate', { expression, returnByValue: true });
  if (r.exceptionDetails) throw new Error(`${expression}: ${r.exceptionDetails.exception?.description}`);
  return r.result.value;
}
async function until(expression, what) {
  for (let i = 0; i < 600; i++) {
    if (await evaluate(expression)) return;
    await new Promise((r) => setTimeout(r, 50));
  }
  throw new Error(`the page never showed ${what}`);
}

try {
  const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
  session = (await send('Target.attachToTarget', { targetId, flatten: true })).sessionId;
  await send('Runtime.enable');
  await send('Log.enable');
  await send('Page.enable');
  await send('Emulation.setDeviceMetricsOverride', {
    width: 1280, height: 720, deviceScaleFactor: 1, mobile: false,
  });
  const url = pathToFileURL(resolve(page)).href;
  const shots = [];
  for (const [k, fragment] of times.entries()) {
    const [t, show = 'visual'] = fragment.split('&show=');
    if (k === 0) {
      await send('Page.navigate', { url: `${url}#t=${fragment}` });
      await until("document.body && document.body.dataset.ready === 'true'", 'its first frame');
    } else {
      await evaluate(`location.hash = ${JSON.stringify(`#t=${fragment}`)}`);
    }
    await until(
      `document.body.dataset.t === String(${Number(t)}) && document.body.dataset.show === '${show}'`,
      `t = ${t} with the ${show} geometry`,
    );
    const seen = await evaluate(`({
      state: window.loadplanView.state(),
      text: document.getElementById('clearance').textContent,
      value: Number(document.getElementById('clearance').dataset.value),
      probe: window.loadplanView.probe(192, 108),
    })`);
    const png = join(outDir, `view-${k + 1}.png`);
    const shot = await send('Page.captureScreenshot', { format: 'png' });
    writeFileSync(png, Buffer.from(shot.data, 'base64'));
    shots.push({ t: Number(t), show, ...seen, png });
  }
  writeFileSync(join(outDir, 'seen.json'), JSON.stringify({ errors, warnings, shots }));
  finish(0);
} catch (e) {
  fail(e.stack || String(e));
}
