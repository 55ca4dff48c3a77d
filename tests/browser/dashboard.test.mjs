// Browser test of the Reckon dashboard against the real binaries: starts a gateway and two
// simulated nodes, opens the dashboard in headless Chromium and checks that tracks draw and
// update live, that the node panel and counters fill in and that recording can be started and
// stopped from the page.
//
//   RECKON_GATEWAY_BIN=build/gateway/reckon-gateway RECKON_NODE_BIN=build/node/reckon-node \
//     node --test tests/browser/dashboard.test.mjs
//
// Optional: RECKON_CHROMIUM (default /usr/bin/chromium), RECKON_KEEP_TMP=1 keeps the temp dir.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { constants as fsc } from 'node:fs';
import { access, mkdtemp, mkdir, rm } from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const CHROMIUM = process.env.RECKON_CHROMIUM || '/usr/bin/chromium';
const LISTEN_RE = /reckon-gateway listening http=(\S+):(\d+) air=(\S+):(\d+)/;
const LAST_SCREENSHOT = '/tmp/reckon-dashboard.png';

const procs = [];          // every process this test started, for the diagnostics and cleanup
const consoleLines = [];   // browser console and page errors
const pageErrors = [];
let tmp, context, page, base, airPort, chromiumStderr = '';

// ---------------------------------------------------------------- processes

/** Starts a binary, keeping the tail of its stdout and stderr for the diagnostics. */
function startProcess(name, bin, args) {
  const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  const p = { name, child, out: '', err: '', exit: null, listeners: [] };
  const keep = (s) => s.slice(-8000);
  child.stdout.on('data', (d) => { p.out = keep(p.out + d); p.listeners.forEach((f) => f()); });
  child.stderr.on('data', (d) => { p.err = keep(p.err + d); });
  p.exited = new Promise((resolve) => child.on('exit', (code, signal) => {
    p.exit = { code, signal };
    p.listeners.forEach((f) => f());
    resolve(p.exit);
  }));
  child.on('error', (e) => { p.err += `\nspawn error: ${e.message}`; });
  procs.push(p);
  return p;
}

/** Resolves with the first stdout match of `re`; rejects if the process exits or time runs out. */
function waitForOutput(p, re, timeoutMs) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${p.name}: no line matching ${re} within ${timeoutMs} ms`)), timeoutMs);
    const check = () => {
      const m = p.out.match(re);
      if (m) { clearTimeout(timer); resolve(m); }
      else if (p.exit) { clearTimeout(timer); reject(new Error(`${p.name} exited early (${JSON.stringify(p.exit)})`)); }
    };
    p.listeners.push(check);
    check();
  });
}

/** SIGTERM, then SIGKILL if it has not gone within `graceMs`. Resolves with how it exited. */
async function stopProcess(p, graceMs = 5000) {
  if (p.exit) return p.exit;
  p.child.kill('SIGTERM');
  const timer = setTimeout(() => p.child.kill('SIGKILL'), graceMs);
  const how = await p.exited;
  clearTimeout(timer);
  return how;
}

// Last resort if the runner itself is torn down: no orphaned gateway or node.
process.on('exit', () => { for (const p of procs) if (!p.exit) p.child.kill('SIGKILL'); });

async function requireExecutable(envName) {
  const bin = process.env[envName];
  if (!bin) throw new Error(`${envName} is not set: point it at the built binary, e.g. ${envName}=build/${envName === 'RECKON_GATEWAY_BIN' ? 'gateway/reckon-gateway' : 'node/reckon-node'}`);
  try { await access(bin, fsc.X_OK); } catch { throw new Error(`${envName}=${bin} does not exist or is not executable`); }
  return path.resolve(bin);
}

function diagnostics(label) {
  const lines = [`\n===== diagnostics: ${label} =====`];
  for (const p of procs) {
    lines.push(`--- ${p.name} (pid ${p.child.pid}, ${p.exit ? `exited ${JSON.stringify(p.exit)}` : 'running'})`);
    lines.push(`stdout tail:\n${p.out.slice(-2500) || '(empty)'}`, `stderr tail:\n${p.err.slice(-2500) || '(empty)'}`);
  }
  lines.push(`--- browser console (last 30):\n${consoleLines.slice(-30).join('\n') || '(empty)'}`);
  if (chromiumStderr) lines.push(`--- chromium launch:\n${chromiumStderr}`);
  console.error(lines.join('\n'));
}

/** A test whose failure prints the processes' output and a screenshot of the page. */
function step(name, fn) {
  test(name, async () => {
    try {
      await fn();
    } catch (err) {
      diagnostics(name);
      if (page) await page.screenshot({ path: '/tmp/reckon-dashboard-failure.png' }).then(
        () => console.error('failure screenshot: /tmp/reckon-dashboard-failure.png'), () => {});
      throw err;
    }
  });
}

// ---------------------------------------------------------------- page helpers

const pointCount = (nodeId) => page.evaluate((id) => {
  const pl = document.querySelector(`polyline.track[data-node-id="${id}"]`);
  return pl ? pl.points.numberOfItems : -1;
}, nodeId);

const text = (sel) => page.locator(sel).first().textContent({ timeout: 2000 });

async function getJSON(p) {
  const res = await fetch(base + p);
  assert.ok(res.ok, `GET ${p}: ${res.status}`);
  return res.json();
}

// ---------------------------------------------------------------- setup

before(async () => {
  const gatewayBin = await requireExecutable('RECKON_GATEWAY_BIN');
  const nodeBin = await requireExecutable('RECKON_NODE_BIN');
  await access(CHROMIUM, fsc.X_OK).catch(() => { throw new Error(`no Chromium at ${CHROMIUM} (apt-get install -y chromium)`); });
  tmp = await mkdtemp(path.join(os.tmpdir(), 'reckon-browser-'));

  try {
    // The nodes' keys, provisioned as an operator does: one keygen per node, the gateway trusting the directory.
    const keys = path.join(tmp, 'keys');
    await mkdir(keys);
    for (const id of [1, 2, 3]) {   // node 3 is started by the magnetic disturbance test
      execFileSync(gatewayBin, ['keygen', '--node-id', String(id), '--output', path.join(keys, `node-${id}.json`)]);
    }
    const gw = startProcess('gateway', gatewayBin, ['serve', '--http', '127.0.0.1:0', '--air', '127.0.0.1:0',
      '--db', path.join(tmp, 'gw.db'), '--web', path.join(REPO, 'web'), '--keys', keys]);
    const m = await waitForOutput(gw, LISTEN_RE, 10000);
    base = `http://${m[1]}:${m[2]}`;
    airPort = Number(m[4]);
    for (const id of [1, 2]) {
      const logDir = path.join(tmp, `node${id}`);
      await mkdir(logDir);
      startProcess(`node ${id}`, nodeBin, ['run', '--air', `127.0.0.1:${airPort}`, '--imu', 'sim:square-4',
        '--node-id', String(id), '--http', '127.0.0.1:0', '--token', 'secret', '--fix-rate', '5', '--log-dir', logDir,
        '--seed', String(id),   // different noise, so the two tracks do not hide each other
        '--key', path.join(keys, `node-${id}.json`), '--region', 'none', '--status-interval', '2']);
    }

    context = await chromium.launchPersistentContext(path.join(tmp, 'chromium-profile'), {
      executablePath: CHROMIUM,
      headless: true,
      args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
        '--disable-component-update', '--disable-sync'],
      viewport: { width: 1280, height: 800 },
      logger: { isEnabled: () => true, log: (n, s, msg) => { if (s === 'error') chromiumStderr += `${msg}\n`; } },
    });
    page = context.pages()[0] || await context.newPage();
    page.on('console', (msg) => consoleLines.push(`[${msg.type()}] ${msg.text()}`));
    page.on('pageerror', (err) => { pageErrors.push(err.message); consoleLines.push(`[pageerror] ${err.message}`); });
    await page.goto(`${base}/`, { timeout: 10000 });
  } catch (err) {
    diagnostics('setup');
    throw err;
  }
});

after(async () => {
  // Every process and the browser go, whatever happened above.
  if (context) await context.close().catch(() => {});
  await Promise.all(procs.map((p) => stopProcess(p, 3000)));
  if (tmp && process.env.RECKON_KEEP_TMP !== '1') await rm(tmp, { recursive: true, force: true });
  else if (tmp) console.error(`temp dir kept: ${tmp}`);
});

// ---------------------------------------------------------------- tests

step('the page connects its WebSocket and lists node 1', async () => {
  await page.waitForFunction(() => document.querySelector('#ws-state')?.textContent === 'live', null, { timeout: 10000 });
  await page.locator('#node-list .node[data-node-id="1"]').waitFor({ timeout: 15000 });
  assert.equal(await text('#node-list .node[data-node-id="1"] .node-name'), 'Node 1');
  await page.waitForFunction(() => /^\d+ s ago$/.test(document.querySelector('.node[data-node-id="1"] .last-seen')?.textContent),
    null, { timeout: 5000 });
});

step('the track of node 1 is drawn and grows live', async () => {
  await page.waitForFunction(() => document.querySelector('polyline.track[data-node-id="1"]')?.points.numberOfItems >= 10,
    null, { timeout: 15000 });
  const first = await pointCount(1);
  // 5 fixes/s: after ~3 s there should be clearly more points.
  await page.waitForFunction((n) => document.querySelector('polyline.track[data-node-id="1"]').points.numberOfItems >= n + 5,
    first, { timeout: 6000 }).catch(async () => {
    throw new Error(`track did not grow: ${first} points, then ${await pointCount(1)}`);
  });

  // The drawn track is the node's current track, and no stored fix is missing from it.
  const [row] = (await getJSON('/api/nodes')).filter((n) => n.id === 1);
  assert.ok(row, '/api/nodes has no node 1');
  const drawnTrack = await page.getAttribute('polyline.track[data-node-id="1"]', 'data-track-id');
  assert.equal(Number(drawnTrack), row.current_track_id, 'drawn track is not the current_track_id');
  const stored = await getJSON(`/api/tracks/${row.current_track_id}/fixes`);
  await page.waitForFunction(([n]) => document.querySelector('polyline.track[data-node-id="1"]').points.numberOfItems >= n,
    [stored.length], { timeout: 3000 }).catch(async () => {
    throw new Error(`store has ${stored.length} fixes of track ${row.current_track_id}, page drew only ${await pointCount(1)}`);
  });

  // Auto-fit: the whole track lies inside the map.
  const boxes = await page.evaluate(() => {
    const r = (el) => { const b = el.getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; };
    return { map: r(document.querySelector('#map')), track: r(document.querySelector('polyline.track[data-node-id="1"]')) };
  });
  const [ml, mt, mr, mb] = boxes.map, [tl, tt, tr, tb] = boxes.track;
  assert.ok(tl >= ml && tt >= mt && tr <= mr && tb <= mb, `track ${boxes.track} not inside map ${boxes.map}`);
});

step('position marker, grid, second node and counters are shown', async () => {
  const marker = page.locator('g.position[data-node-id="1"]');
  assert.equal(await marker.getAttribute('visibility'), 'visible');
  assert.match(await marker.getAttribute('transform'), /^translate\(/);
  assert.ok(Number.isFinite(Number(await marker.getAttribute('data-heading'))), 'marker has no heading');
  // Markers are drawn after (on top of) the tracks.
  assert.ok(await page.evaluate(() => document.querySelector('#tracks').compareDocumentPosition(
    document.querySelector('g.position[data-node-id="1"]')) & Node.DOCUMENT_POSITION_FOLLOWING));
  assert.ok(await page.locator('#grid .grid-label').count() >= 4, 'grid has no labels');
  assert.match(await text('#grid .grid-label'), /^-?\d+(\.\d+)? m$/);

  await page.waitForFunction(() => document.querySelector('polyline.track[data-node-id="2"]')?.points.numberOfItems >= 5,
    null, { timeout: 10000 });
  const strokes = await page.$$eval('polyline.track', (els) => els.map((e) => e.getAttribute('stroke')));
  assert.equal(new Set(strokes).size, strokes.length, `nodes share a colour: ${strokes}`);

  await page.waitForFunction(() => Number(document.querySelector('#stat-frames-received').textContent.replace(/,/g, '')) > 0 &&
    Number(document.querySelector('#stat-fixes-stored').textContent.replace(/,/g, '')) > 0, null, { timeout: 6000 });
  assert.match(await text('#stat-frames-rejected'), /^[\d,]+$/);
});

step('Start recording on node 1 is sent, acked and starts a new track', async () => {
  const oldTrack = Number(await page.getAttribute('polyline.track[data-node-id="1"]', 'data-track-id'));
  await page.click('button.record-start[data-node-id="1"]');
  await page.waitForFunction(() => /^start: (pending|acked)$/.test(document.querySelector('.command-state[data-node-id="1"]').textContent),
    null, { timeout: 5000 }).catch(async () => {
    throw new Error(`no start command shown within 5 s: "${await text('.command-state[data-node-id="1"]')}", ` +
      `error area "${await text('#error')}", /api/nodes: ${JSON.stringify(await getJSON('/api/nodes'))}`);
  });
  await page.waitForFunction(() => document.querySelector('.command-state[data-node-id="1"]').textContent === 'start: acked' &&
    document.querySelector('.node[data-node-id="1"] .rec-state').textContent === 'recording', null, { timeout: 10000 })
    .catch(async () => {
      throw new Error(`not acked/recording within 10 s: command "${await text('.command-state[data-node-id="1"]')}", ` +
        `state "${await text('.node[data-node-id="1"] .rec-state')}", /api/nodes: ${JSON.stringify(await getJSON('/api/nodes'))}`);
    });
  assert.equal(await page.isVisible('#error'), false, `error shown: ${await text('#error')}`);
  // A new recording starts a fresh track at the origin, which replaces the drawn one.
  await page.waitForFunction((t) => Number(document.querySelector('polyline.track[data-node-id="1"]').dataset.trackId) > t,
    oldTrack, { timeout: 5000 }).catch(() => { throw new Error(`track ${oldTrack} still drawn after recording started`); });
  await page.waitForFunction(() => document.querySelector('polyline.track[data-node-id="1"]').points.numberOfItems >= 3,
    null, { timeout: 5000 });
  await page.screenshot({ path: path.join(tmp, 'dashboard.png') });
  await page.screenshot({ path: LAST_SCREENSHOT });
});

step('a refused command shows the gateway\'s error message', async () => {
  // The real gateway has no reason to refuse here, so the answer is stubbed in the browser.
  const route = '**/api/nodes/2/record';
  await page.route(route, (r) => r.fulfill({ status: 400, contentType: 'application/json',
    body: JSON.stringify({ error: 'test: node 2 refused the command' }) }));
  await page.click('button.record-start[data-node-id="2"]');
  await page.locator('#error').waitFor({ state: 'visible', timeout: 3000 });
  assert.match(await text('#error'), /test: node 2 refused the command/);
  await page.unroute(route);
  await page.click('#error-dismiss');
  assert.equal(await page.isVisible('#error'), false);
});

step('Stop recording on node 1 is acked', async () => {
  await page.click('button.record-stop[data-node-id="1"]');
  await page.waitForFunction(() => document.querySelector('.command-state[data-node-id="1"]').textContent === 'stop: acked' &&
    document.querySelector('.node[data-node-id="1"] .rec-state').textContent === 'not recording', null, { timeout: 10000 })
    .catch(async () => {
      throw new Error(`stop not acked within 10 s: "${await text('.command-state[data-node-id="1"]')}"`);
    });
});

// Node 3's emulated field has a magnet beside the sensor from 10 s to 22 s of its run
// (--sim-mag-disturbance): the flag must appear on its panel while that lasts, and not before
// or after, and never on node 1.
step('"magnetic disturbance" shows on a node while its field is disturbed, and only then', async () => {
  const nodeBin = await requireExecutable('RECKON_NODE_BIN');
  const logDir = path.join(tmp, 'node3');
  await mkdir(logDir);
  const started = Date.now();
  startProcess('node 3', nodeBin, ['run', '--air', `127.0.0.1:${airPort}`, '--imu', 'sim:square-4',
    '--node-id', '3', '--http', '127.0.0.1:0', '--fix-rate', '2', '--log-dir', logDir, '--seed', '3',
    '--key', path.join(tmp, 'keys', 'node-3.json'), '--region', 'none', '--status-interval', '1',
    '--sim-mag-disturbance', '10,22']);
  const alert = '.node[data-node-id="3"] .mag-alert';
  const magText = '.node[data-node-id="3"] .mag-text';
  // Before the magnet: the status says the field is trusted, no alert.
  await page.waitForFunction((sel) => /^trusted, 0 rejected$/.test(document.querySelector(sel)?.textContent ?? ''),
    magText, { timeout: 9000 }).catch(async () => {
    throw new Error(`node 3 never reported a trusted field before the magnet: "${await text(magText).catch(() => '?')}"`);
  });
  assert.equal(await page.locator(alert).isVisible(), false, 'alert shown before the disturbance');
  assert.ok(Date.now() - started < 10000, 'the trusted state was seen too late to be before the magnet');
  // During it: shown.
  await page.locator(alert).waitFor({ state: 'visible', timeout: 20000 }).catch(async () => {
    throw new Error(`no "magnetic disturbance" while the field is disturbed: "${await text(magText).catch(() => '?')}"`);
  });
  assert.equal(await text(alert), 'magnetic disturbance');
  assert.match(await text(magText), /^disturbed, [\d,]+ rejected$/);
  assert.equal(await page.locator('.node[data-node-id="1"] .mag-alert').isVisible(), false, 'node 1 flagged too');
  await page.screenshot({ path: path.join(tmp, 'dashboard-mag.png') });
  // After it: gone, the count kept.
  await page.locator(alert).waitFor({ state: 'hidden', timeout: 25000 }).catch(async () => {
    throw new Error(`"magnetic disturbance" still shown after the magnet went: "${await text(magText).catch(() => '?')}"`);
  });
  assert.match(await text(magText), /^trusted, [1-9][\d,]* rejected$/);
});

step('on a phone-width screen the panel is below the map', async () => {
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(300);
  const [map, panel] = await Promise.all(['.map-wrap', '.panel'].map((s) => page.locator(s).boundingBox()));
  assert.ok(panel.y >= map.y + map.height - 1, `panel (y=${panel.y}) not below map (bottom ${map.y + map.height})`);
  assert.ok(map.width <= 390 && panel.width <= 390, 'page wider than the phone');
  await page.screenshot({ path: path.join(tmp, 'dashboard-phone.png'), fullPage: true });
  await page.screenshot({ path: '/tmp/reckon-dashboard-phone.png', fullPage: true });
  assert.deepEqual(pageErrors, [], 'uncaught errors in the page');
});

step('the gateway and the nodes stop cleanly on SIGTERM', async () => {
  await context.close();
  context = null;
  page = null;
  // Nodes first, so the gateway is not left answering a node that is still talking.
  for (const p of [...procs.filter((q) => q.name !== 'gateway'), ...procs.filter((q) => q.name === 'gateway')]) {
    assert.equal(p.exit, null, `${p.name} died during the test: ${JSON.stringify(p.exit)}`);
    const how = await stopProcess(p, 5000);
    assert.equal(how.code, 0, `${p.name} did not exit 0 on SIGTERM: ${JSON.stringify(how)}`);
  }
});
