// Reckon dashboard: draws each node's dead-reckoned track live from the gateway's HTTP API and
// WebSocket. Plain ES module, no build step, no external resources.

const POLL_MS = 2000;           // /api/nodes + /api/stats: last-seen and command state
const LINK_LOST_MS = 90000;     // no frame for three status intervals (30 s each): the link is down
const BACKOFF_MIN_MS = 500;     // WebSocket reconnect delay, doubled per failure...
const BACKOFF_MAX_MS = 10000;   // ...up to this
const MIN_EXTENT_M = 2;         // never zoom in further than this, so one fix is not a dot-sized map
const PAD_PX = 44;              // room around the tracks for the grid labels and the markers
const GRID_TARGET_PX = 70;      // aim for grid lines about this far apart
const SVG_NS = 'http://www.w3.org/2000/svg';
// Okabe-Ito derived, darkened where needed so each colour reads on the light background.
const PALETTE = ['#0072b2', '#d55e00', '#009e73', '#cc3d99', '#8a6d00', '#5b4db3', '#007c89', '#555555'];

const $ = (sel) => document.querySelector(sel);
const nodes = new Map();        // node id -> node model (see ensureNode)
const errors = new Map();       // error source -> message; several sources can fail at once
let view = null;                // current world->pixel mapping {s, tx, ty, w, h}
let renderQueued = false;
let backoffMs = BACKOFF_MIN_MS;

// ---------------------------------------------------------------- HTTP

/** Fetches JSON; a non-2xx answer throws with the gateway's own `error` message when it has one. */
async function api(path, options = {}) {
  const res = await fetch(path, { cache: 'no-store', ...options });
  let body = null;
  try { body = await res.json(); } catch { /* empty or non-JSON body: report the status below */ }
  if (!res.ok) {
    const msg = body && typeof body.error === 'string' ? body.error : `${res.status} ${res.statusText}`;
    throw new Error(msg);
  }
  return body;
}

function setError(source, message) {
  if (message) errors.set(source, message); else errors.delete(source);
  $('#error-text').textContent = [...errors.values()].join(' · ');
  $('#error').hidden = errors.size === 0;
}

// ---------------------------------------------------------------- model

function colourOf(id) {
  const n = PALETTE.length;
  return PALETTE[(((id - 1) % n) + n) % n];
}

/** The node's model, created with its panel entry, polyline and marker on first sight. */
function ensureNode(id) {
  let node = nodes.get(id);
  if (node) return node;
  node = {
    id, colour: colourOf(id),
    info: { id, last_seen_ms: 0, recording: false, current_track_id: 0, fix_count: 0, command: null, status: null, link: null },
    trackId: 0, trackCount: 0, fixes: [], last: null, bounds: null,
    drawn: 0, rebuild: true,   // how many fixes the polyline already has; rebuild: redraw it all
    busy: false,               // a command is in flight
    commandSetAt: -Infinity,   // performance.now() when the gateway accepted our last command
  };
  node.polyline = svgEl('polyline', { class: 'track', 'data-node-id': id, stroke: node.colour });
  $('#tracks').append(node.polyline);
  node.marker = makeMarker(node);
  $('#markers').append(node.marker);
  node.li = makePanelEntry(node);
  nodes.set(id, node);
  return node;
}

/** Switches the drawn track; a new recording starts afresh at the origin, so nothing carries over. */
function setTrack(node, trackId) {
  if (node.trackId === trackId) return;
  node.trackId = trackId;
  node.fixes = [];
  node.last = null;
  node.bounds = null;
  node.rebuild = true;
  node.polyline.setAttribute('data-track-id', trackId);
}

/** Adds fixes of the node's current track, keeping them in seq order and dropping duplicates
 *  (history and live fixes overlap after every (re)connect). Returns how many were new. */
function addFixes(node, list) {
  const before = node.fixes.length;
  const lastSeq = before ? node.fixes[before - 1].seq : -Infinity;
  if (list.every((f, i) => f.seq > (i ? list[i - 1].seq : lastSeq))) {
    for (const f of list) node.fixes.push(pick(f));   // the common live case: plain append
  } else {
    const bySeq = new Map(node.fixes.map((f) => [f.seq, f]));
    for (const f of list) if (!bySeq.has(f.seq)) bySeq.set(f.seq, pick(f));
    node.fixes = [...bySeq.values()].sort((a, b) => a.seq - b.seq);
    node.rebuild = true;
  }
  const top = list.reduce((a, f) => (!a || f.seq > a.seq ? f : a), null);
  if (top && (!node.last || top.seq >= node.last.seq)) node.last = top;
  node.bounds = extend(node.rebuild ? null : node.bounds, node.rebuild ? node.fixes : node.fixes.slice(before));
  return node.fixes.length - before;
}

/** Yaw for people: whole degrees 0..359, counter-clockwise from east. */
const headingDeg = (f) => (Math.round(yawOf(f) * 180 / Math.PI) + 360) % 360;

const pick = (f) => ({ seq: f.seq, x: f.x, y: f.y });  // all a track point needs

function extend(b, fixes) {
  for (const f of fixes) {
    if (!b) b = { minX: f.x, maxX: f.x, minY: f.y, maxY: f.y };
    else {
      b.minX = Math.min(b.minX, f.x); b.maxX = Math.max(b.maxX, f.x);
      b.minY = Math.min(b.minY, f.y); b.maxY = Math.max(b.maxY, f.y);
    }
  }
  return b;
}

/** Yaw in radians, counter-clockwise from east, from the body-to-ENU quaternion. */
function yawOf(f) {
  const { qw = 1, qx = 0, qy = 0, qz = 0 } = f;   // no attitude in the fix: draw it pointing east
  return Math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
}

// ---------------------------------------------------------------- data flow

/** Copies a /api/nodes row, requested at `askedAt`, into the model (loadNodeTrack switches the
 *  drawn track). An answer asked for before our last command was accepted has an older command
 *  state: keep ours, or "start: pending" would flicker back to the previous command. */
function applyNodeInfo(row, askedAt) {
  const node = ensureNode(row.id);
  const keep = node.commandSetAt > askedAt ? { command: node.info.command } : {};
  node.info = { ...node.info, ...row, ...keep };
  return node;
}

/** Loads one node's current track from the store. */
async function loadNodeTrack(node) {
  const trackId = node.info.current_track_id;
  // The track list tells how many tracks the node has and confirms the current one exists.
  const tracks = await api(`/api/nodes/${node.id}/tracks`);
  node.trackCount = tracks.length;
  if (!trackId || !tracks.some((t) => t.id === trackId)) return;
  const fixes = await api(`/api/tracks/${trackId}/fixes`);
  // The store is authoritative for which track is current, even an older id (a gateway started
  // on a fresh database) - unless a live fix of a newer track arrived while we waited.
  if (node.info.current_track_id !== trackId) return;
  setTrack(node, trackId);
  addFixes(node, fixes);
  scheduleRender();
}

/** Loads all nodes and their current tracks: on start and after every WebSocket (re)connect. */
async function loadHistory() {
  try {
    const askedAt = performance.now();
    const rows = await api('/api/nodes');
    await Promise.all(rows.map((row) => loadNodeTrack(applyNodeInfo(row, askedAt))));
    setError('history', null);
  } catch (err) {
    setError('history', `Could not load history: ${err.message}`);
  }
  scheduleRender();
}

const isFix = (m) => ['node_id', 'track_id', 'seq', 'x', 'y'].every((k) => Number.isFinite(m[k]));

/** One live fix from the WebSocket. */
function onFix(fix) {
  if (!isFix(fix)) return;
  const node = ensureNode(fix.node_id);
  if (fix.track_id < node.trackId) return;               // late fix of a finished track
  if (fix.track_id > node.trackId) {                     // a new track: replace the drawn one
    setTrack(node, fix.track_id);
    node.info.current_track_id = fix.track_id;
    node.trackCount += 1;
  }
  if (addFixes(node, [fix]) > 0) node.info.fix_count += 1;   // until the next poll corrects it
  node.info.recording = fix.recording;
  node.info.last_seen_ms = Math.max(node.info.last_seen_ms, fix.received_ms || Date.now());
  scheduleRender();
}

function connect() {
  const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
  const ws = new WebSocket(url);
  ws.addEventListener('open', () => {
    backoffMs = BACKOFF_MIN_MS;
    setWsState('live');
    // Fixes sent while we were not subscribed (before the first open, or while reconnecting)
    // only come back through the store; addFixes drops the ones we already have.
    loadHistory();
  });
  ws.addEventListener('message', (ev) => {
    let msg;
    try { msg = JSON.parse(ev.data); } catch { return; }   // not ours to interpret
    if (msg && msg.type === 'fix') onFix(msg);             // other types are for later versions
  });
  ws.addEventListener('close', () => {
    setWsState('reconnecting');
    const delay = backoffMs * (0.75 + Math.random() * 0.5);  // jitter: clients don't stampede
    backoffMs = Math.min(backoffMs * 2, BACKOFF_MAX_MS);
    setTimeout(connect, delay);
  });
}

function setWsState(text) {
  const el = $('#ws-state');
  el.textContent = text;
  el.dataset.state = text;
}

/** Polls node rows (last seen, recording, command) and the gateway counters. */
async function poll() {
  const askedAt = performance.now();
  const [rows, stats] = await Promise.allSettled([api('/api/nodes'), api('/api/stats')]);
  if (rows.status === 'fulfilled') {
    for (const row of rows.value) {
      const known = nodes.has(row.id);
      const node = applyNodeInfo(row, askedAt);
      // A node or track we have not drawn yet (e.g. a fix we missed): fetch it from the store.
      if (!known || (row.current_track_id && row.current_track_id > node.trackId)) {
        loadNodeTrack(node).catch((err) => setError('history', `Could not load track: ${err.message}`));
      }
    }
  }
  if (stats.status === 'fulfilled') showStats(stats.value);
  const failed = [rows, stats].find((r) => r.status === 'rejected');
  setError('poll', failed ? `Gateway not answering: ${failed.reason.message}` : null);
  scheduleRender();
  setTimeout(poll, POLL_MS);   // after the answer, so slow answers never pile up
}

function showStats(stats) {
  const set = (id, v) => { $(id).textContent = Number.isFinite(v) ? v.toLocaleString('en') : '–'; };
  set('#stat-frames-received', stats.frames_received);
  set('#stat-frames-rejected', stats.frames_rejected);
  set('#stat-fixes-stored', stats.fixes_stored);
  const r = stats.rejected_by_reason || {};
  const pair = (a, b) => (Number.isFinite(a) && Number.isFinite(b) ? `${a.toLocaleString('en')} / ${b.toLocaleString('en')}` : '–');
  $('#stat-rejected-auth').textContent = pair(r.mic, r.replay);
  $('#stat-rejected-other').textContent = pair(r.unknown_node, r.malformed);
  set('#stat-duplicate-frames', stats.duplicate_frames);
  $('#stat-bytes-per-fix').textContent = Number.isFinite(stats.bytes_per_fix) ? stats.bytes_per_fix.toFixed(1) : '–';
}

async function sendRecord(node, action) {
  if (node.busy) return;
  node.busy = true;
  updatePanel(node);
  try {
    const res = await api(`/api/nodes/${node.id}/record`, {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ action }),
    });
    node.info.command = { action: res.action || action, state: res.state || 'pending', issued_ms: Date.now() };
    node.commandSetAt = performance.now();
    setError(`record-${node.id}`, null);
  } catch (err) {
    setError(`record-${node.id}`, `Node ${node.id}: could not ${action} recording: ${err.message}`);
  } finally {
    node.busy = false;
    updatePanel(node);
  }
}

/** POST /api/nodes/{id}/command: a setting for the node (fix interval, estimator). */
async function sendCommand(node, body, what) {
  if (node.busy) return;
  node.busy = true;
  updatePanel(node);
  try {
    const res = await api(`/api/nodes/${node.id}/command`, {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(body),
    });
    node.info.command = { ...res, state: res.state || 'pending' };
    node.commandSetAt = performance.now();
    setError(`command-${node.id}`, null);
  } catch (err) {
    setError(`command-${node.id}`, `Node ${node.id}: could not ${what}: ${err.message}`);
  } finally {
    node.busy = false;
    updatePanel(node);
  }
}

// ---------------------------------------------------------------- panel

function makePanelEntry(node) {
  const li = $('#node-template').content.firstElementChild.cloneNode(true);
  li.dataset.nodeId = node.id;
  li.querySelector('.swatch').style.background = node.colour;
  li.querySelector('.node-name').textContent = `Node ${node.id}`;
  li.querySelector('.command-state').dataset.nodeId = node.id;
  for (const [cls, action] of [['.record-start', 'start'], ['.record-stop', 'stop']]) {
    const btn = li.querySelector(cls);
    btn.dataset.nodeId = node.id;
    btn.setAttribute('aria-label', `${action === 'start' ? 'Start' : 'Stop'} recording on node ${node.id}`);
    btn.addEventListener('click', () => sendRecord(node, action));
  }
  const intervalForm = li.querySelector('.fix-interval-form');
  intervalForm.addEventListener('submit', (ev) => {
    ev.preventDefault();
    const s = Number(li.querySelector('.fix-interval-input').value);
    sendCommand(node, { command: 'set_fix_interval', fix_interval_s: s }, 'set the fix interval');
  });
  const estimatorForm = li.querySelector('.estimator-form');
  estimatorForm.addEventListener('submit', (ev) => {
    ev.preventDefault();
    const name = li.querySelector('.estimator-input').value.trim();
    sendCommand(node, { command: 'set_estimator', estimator: name }, 'set the estimator');
  });
  for (const sel of ['.fix-interval-input', '.estimator-input']) li.querySelector(sel).dataset.nodeId = node.id;
  // Keep the list in id order whatever order the nodes were heard in.
  const list = $('#node-list');
  const next = [...list.children].find((el) => Number(el.dataset.nodeId) > node.id);
  list.insertBefore(li, next || null);
  $('#nodes-empty').hidden = true;
  return li;
}

function updatePanel(node) {
  const q = (sel) => node.li.querySelector(sel);
  const { info, last } = node;
  node.li.dataset.recording = info.recording;
  q('.rec-state').textContent = info.recording ? 'recording' : 'not recording';
  q('.fix-count').textContent = info.fix_count.toLocaleString('en');
  const count = node.trackCount > 1 ? `, ${node.trackCount} in store` : '';
  q('.track-text').textContent = node.trackId ? `#${node.trackId} (${node.fixes.length} fixes${count})` : '–';
  q('.position-text').textContent = last
    ? `x ${last.x.toFixed(2)} m, y ${last.y.toFixed(2)} m` : '–';
  q('.motion-text').textContent = last ? (last.stationary ? 'at rest' : 'moving') : '–';
  q('.heading-text').textContent = last ? `${headingDeg(last)}° (CCW from east)` : '–';
  const cmd = info.command;
  q('.command-state').textContent = node.busy ? 'sending…' : cmd ? `${commandLabel(cmd)}: ${cmd.state}` : 'none';
  q('.command-state').dataset.state = cmd ? cmd.state : '';
  // aria-disabled rather than disabled: a disabled button would drop the keyboard focus.
  for (const sel of ['.record-start', '.record-stop', '.fix-interval-set', '.estimator-set']) {
    q(sel).setAttribute('aria-disabled', node.busy);
  }
  const st = info.status;
  q('.battery-text').textContent = !st ? '–' : st.battery_percent == null ? 'unknown' : `${st.battery_percent} %`;
  q('.queue-text').textContent = !st ? '–' : st.queue_depth === 0 ? 'empty' : `${st.queue_depth.toLocaleString('en')} fixes waiting`;
  q('.settings-text').textContent = !st ? '–'
    : `${st.estimator ?? `estimator #${st.estimator_id}`}, every ${+st.fix_interval_s.toFixed(2)} s`;
  updateMagnetometer(node, st);
  updateLink(node);
  updateLastSeen(node);
}

/**
 * "magnetic disturbance" while the node's newest status says its newest magnetometer reading was
 * rejected (mag_disturbed true), and not otherwise; null keys: the node does not report it (an
 * older node, or an estimator without the magnetometer).
 */
function updateMagnetometer(node, st) {
  const disturbed = st?.mag_disturbed === true;
  node.li.querySelector('.mag-alert').hidden = !disturbed;
  const el = node.li.querySelector('.mag-text');
  el.dataset.disturbed = String(disturbed);
  if (!st) { el.textContent = '–'; return; }
  if (st.mag_disturbed == null) { el.textContent = 'not reported'; return; }
  const n = Number(st.mag_rejected_samples) || 0;
  el.textContent = `${disturbed ? 'disturbed' : 'trusted'}, ${n.toLocaleString('en')} rejected`;
}

/** "start" and "stop" as the record buttons name them; the settings with their value. */
function commandLabel(cmd) {
  if (cmd.action === 'set_fix_interval' && Number.isFinite(cmd.fix_interval_s)) return `every ${cmd.fix_interval_s} s`;
  if (cmd.action === 'set_estimator') return `use ${cmd.estimator ?? `#${cmd.estimator_id}`}`;
  return cmd.action;
}

/** Signal of the node's newest accepted frame; "lost" when none came for LINK_LOST_MS. */
function updateLink(node) {
  const el = node.li.querySelector('.link-text');
  const link = node.info.link;
  if (!link) { el.textContent = '–'; el.dataset.lost = 'false'; return; }
  const lost = Date.now() - link.heard_ms > LINK_LOST_MS;
  const rssi = Number.isFinite(link.rssi_dbm) ? `${Math.round(link.rssi_dbm)} dBm` : '';
  const snr = Number.isFinite(link.snr_db) ? `SNR ${link.snr_db.toFixed(1)}` : '';
  const signal = [rssi, snr].filter(Boolean).join(', ');
  el.textContent = lost ? `lost${rssi ? ` (was ${rssi})` : ''}` : signal || 'up';
  el.dataset.lost = String(lost);
}

function updateLastSeen(node) {
  const el = node.li.querySelector('.last-seen');
  const t = node.info.last_seen_ms;
  if (!t) { el.textContent = 'never'; return; }
  // Gateway and browser clocks may differ a little: never show a time in the future.
  const s = Math.max(0, Math.round((Date.now() - t) / 1000));
  el.textContent = s < 120 ? `${s} s ago` : s < 7200 ? `${Math.round(s / 60)} min ago` : `${Math.round(s / 3600)} h ago`;
  el.title = new Date(t).toLocaleString();
}

// ---------------------------------------------------------------- map

function svgEl(name, attrs = {}) {
  const el = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  return el;
}

function makeMarker(node) {
  const g = svgEl('g', { class: 'position', 'data-node-id': node.id, visibility: 'hidden' });
  const arrow = svgEl('g', { class: 'heading' });
  // Drawn pointing east (+x); the group is rotated to the heading.
  arrow.append(svgEl('path', { class: 'heading-arrow', d: 'M -7 -7 L 20 0 L -7 7 L -2 0 Z', fill: node.colour }));
  g.append(arrow, svgEl('circle', { r: 4, fill: '#fff', stroke: node.colour, 'stroke-width': 2 }), svgEl('title'));
  return g;
}

/** World->pixel mapping that fits all current tracks. Kept while the tracks still fill it
 *  reasonably, so the map does not re-zoom on every fix. */
function fitView(w, h) {
  let b = null;
  for (const n of nodes.values()) if (n.bounds) b = extend(b, [{ x: n.bounds.minX, y: n.bounds.minY }, { x: n.bounds.maxX, y: n.bounds.maxY }]);
  if (!b) b = { minX: -MIN_EXTENT_M / 2, maxX: MIN_EXTENT_M / 2, minY: -MIN_EXTENT_M / 2, maxY: MIN_EXTENT_M / 2 };
  if (view && view.w === w && view.h === h && contains(view, b) && !tooLoose(view, b)) return view;
  const pad = padPx(w, h);
  const ex = Math.max(b.maxX - b.minX, MIN_EXTENT_M), ey = Math.max(b.maxY - b.minY, MIN_EXTENT_M);
  // 15% margin in world units, so growing tracks stay in view for a while before a refit.
  const s = Math.min((w - 2 * pad) / (ex * 1.15), (h - 2 * pad) / (ey * 1.15));
  const cx = (b.minX + b.maxX) / 2, cy = (b.minY + b.maxY) / 2;
  return { s, tx: w / 2 - s * cx, ty: h / 2 + s * cy, w, h };
}

const toPx = (v, x, y) => [v.tx + v.s * x, v.ty - v.s * y];
// A small map (a phone in landscape) cannot afford the full padding.
const padPx = (w, h) => Math.min(PAD_PX, w / 5, h / 5);

function contains(v, b) {
  const pad = padPx(v.w, v.h);
  const [x0, y0] = toPx(v, b.minX, b.maxY), [x1, y1] = toPx(v, b.maxX, b.minY);
  return x0 >= pad && y0 >= pad && x1 <= v.w - pad && y1 <= v.h - pad;
}

/** True when the tracks use under half of the view, and zooming in is still allowed. */
function tooLoose(v, b) {
  const iw = v.w - 2 * padPx(v.w, v.h), ih = v.h - 2 * padPx(v.w, v.h);
  const used = Math.max((b.maxX - b.minX) * v.s / iw, (b.maxY - b.minY) * v.s / ih);
  const atMinZoom = Math.min(iw, ih) / v.s <= MIN_EXTENT_M * 1.2;
  return used < 0.45 && !atMinZoom;
}

/** 1, 2 or 5 times a power of ten, so that lines are about GRID_TARGET_PX apart. */
function gridStep(s) {
  const raw = GRID_TARGET_PX / s;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * p).find((st) => st >= raw * 0.999);
}

function drawGrid(v) {
  const g = $('#grid');
  g.replaceChildren();
  const step = gridStep(v.s);
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const label = (m) => `${(Math.abs(m) < step / 2 ? 0 : m).toFixed(digits)} m`;
  const x0 = -v.tx / v.s, x1 = (v.w - v.tx) / v.s;       // visible world x range
  const y0 = (v.ty - v.h) / v.s, y1 = v.ty / v.s;        // visible world y range
  for (let i = Math.ceil(x0 / step); i * step <= x1; i++) {
    const [px] = toPx(v, i * step, 0);
    g.append(svgEl('line', { x1: px, y1: 0, x2: px, y2: v.h, class: i === 0 ? 'axis' : 'gridline' }));
    if (px > v.w - 40) continue;   // no room for the label at the right edge
    const t = svgEl('text', { x: px + 3, y: v.h - 6, class: 'grid-label' });
    t.textContent = label(i * step);
    g.append(t);
  }
  for (let j = Math.ceil(y0 / step); j * step <= y1; j++) {
    const [, py] = toPx(v, 0, j * step);
    g.append(svgEl('line', { x1: 0, y1: py, x2: v.w, y2: py, class: j === 0 ? 'axis' : 'gridline' }));
    if (py < 14 || py > v.h - 20) continue;   // would clash with the edge or the x labels
    const t = svgEl('text', { x: 4, y: py - 4, class: 'grid-label' });
    t.textContent = label(j * step);
    g.append(t);
  }
  $('#map-scale').textContent = `Grid ${label(step)} · x east, y north`;
}

/** Brings the polyline up to date: appends new fixes, or rewrites it after a reorder/new track. */
function drawTrack(node) {
  const pl = node.polyline;
  if (node.rebuild) {
    pl.setAttribute('points', node.fixes.map((f) => `${f.x},${f.y}`).join(' '));
    node.rebuild = false;
  } else {
    const svg = $('#map');
    for (let i = node.drawn; i < node.fixes.length; i++) {
      const p = svg.createSVGPoint();
      p.x = node.fixes[i].x; p.y = node.fixes[i].y;
      pl.points.appendItem(p);
    }
  }
  node.drawn = node.fixes.length;
}

function drawMarker(node, v) {
  const f = node.last;
  node.marker.setAttribute('visibility', f ? 'visible' : 'hidden');
  if (!f) return;
  const [px, py] = toPx(v, f.x, f.y);
  const deg = yawOf(f) * 180 / Math.PI;
  node.marker.setAttribute('transform', `translate(${px.toFixed(1)} ${py.toFixed(1)})`);
  // Screen y points down, so a counter-clockwise ENU yaw is a negative SVG rotation.
  node.marker.firstChild.setAttribute('transform', `rotate(${(-deg).toFixed(1)})`);
  node.marker.dataset.heading = deg.toFixed(1);
  node.marker.lastChild.textContent = `Node ${node.id}: x ${f.x.toFixed(2)} m, y ${f.y.toFixed(2)} m, heading ${headingDeg(f)}°`;
}

function scheduleRender() {
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(render);
}

function render() {
  renderQueued = false;
  const svg = $('#map');
  const { width, height } = svg.getBoundingClientRect();
  if (width < 10 || height < 10) return;
  const w = Math.round(width), h = Math.round(height);
  const next = fitView(w, h);
  if (next !== view) {
    view = next;
    svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
    drawGrid(view);
    // Tracks stay in metres; only this transform changes on a zoom. It also flips y to north-up.
    $('#tracks').setAttribute('transform', `matrix(${view.s} 0 0 ${-view.s} ${view.tx} ${view.ty})`);
  }
  let any = false;
  for (const node of nodes.values()) {
    drawTrack(node);
    drawMarker(node, view);
    updatePanel(node);
    any = any || node.fixes.length > 0;
  }
  $('#map-empty').hidden = any;
}

// ---------------------------------------------------------------- start

function start() {
  $('#error-dismiss').addEventListener('click', () => { errors.clear(); setError('', null); });
  new ResizeObserver(() => { view = null; scheduleRender(); }).observe($('#map'));
  setInterval(() => nodes.forEach(updateLastSeen), 1000);
  // History first so stored tracks show even if the WebSocket cannot connect; connect() loads
  // it again once subscribed, which fills the gap between the two.
  loadHistory().finally(connect);
  poll();   // the counters now; it re-arms itself every POLL_MS
}

start();
