// Checks the viewer that `handrig serve` serves, in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core; WebGL through SwiftShader):
//   node tests/web/serve_check.mjs BASE_URL CHECK.json OUT.json
// CHECK.json: {"query": "?model=alice&rate=60", "live": true, "poses": 30, "take": false,
//              "screenshot": "/tmp/viewer.png", "timeout_s": 60, "landmarks": true}
// (every key optional; see tests/web/README.md).
// Opens BASE_URL + query, waits for window.handrigViewer.ready, and, with live, subscribes to
// BASE_URL/live itself (fetch, independently of the page) to compare what the server sent
// with the rotations the page reads back from its bones; with take, plays, pauses and seeks
// the take's clip and compares the bones with the clip's keys (from the .glb, parsed here).
// Writes OUT.json (schema in tests/web/README.md); exit 0 when the page ran without errors,
// 1 on a page error or timeout (OUT.json says why), 2 on usage, 3 when Chromium is missing.
import { mkdtemp, readFile, rm, writeFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const [baseArg, checkFile, outFile] = process.argv.slice(2);
if (!baseArg || !checkFile || !outFile) {
  console.error('usage: node serve_check.mjs BASE_URL CHECK.json OUT.json');
  process.exit(2);
}
const base = baseArg.replace(/\/+$/, '');
const check = JSON.parse(await readFile(checkFile, 'utf8'));
const timeoutMs = (check.timeout_s ?? 60) * 1000;
const executablePath = process.env.HANDRIG_CHROMIUM ?? '/usr/bin/chromium';
if (!existsSync(executablePath)) {
  console.error(`${executablePath} not found: run tools/setup.sh --with-web`);
  process.exit(3);
}

const out = {
  ok: false, error: null, url: base + '/' + (check.query ?? ''), browser: null, webgl: null,
  ready: false, model: null, kind: null, model_url: null, skinned_mesh: false, vertex_count: 0,
  bone_count: 0, bone_names: [], landmark_count: 0, landmarks: null, drawn_fraction: null,
  poses_applied: 0, live: null, stream: null, history: 0, matched: 0, unmatched_seqs: [], max_abs_diff: null, max_angle_deg: 0,
  take: null, console_errors: [], page_errors: [], screenshot: check.screenshot ?? null, elapsed_s: 0,
};
const started = Date.now();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// ---- quaternions: sign-insensitive difference and angle ------------------------------------
function quatDiff(a, b) {
  let plus = 0, minus = 0;
  for (let i = 0; i < 4; ++i) {
    plus = Math.max(plus, Math.abs(a[i] - b[i]));
    minus = Math.max(minus, Math.abs(a[i] + b[i]));
  }
  return Math.min(plus, minus);
}
function quatAngleDeg(a, b) {
  const na = Math.hypot(...a), nb = Math.hypot(...b);
  const dot = Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]) / (na * nb);
  return (2 * Math.acos(Math.min(1, dot)) * 180) / Math.PI;
}

// ---- the node-side subscriber to BASE_URL/live (Server-Sent Events over fetch) ---------------
function subscribe(url) {
  const s = { url, status: null, hello: null, received: 0, first_seq: null, last_seq: null, ended: false,
              keepalives: 0, error: null, poses: new Map(), abort: new AbortController() };
  const handle = (event, data) => {
    if (event === 'hello') s.hello = JSON.parse(data);
    else if (event === 'end') s.ended = true;
    else if (event === 'pose') {
      const p = JSON.parse(data);
      s.received++;
      s.first_seq ??= p.seq;
      s.last_seq = p.seq;
      if (s.poses.size < 200000) s.poses.set(p.seq, p.rotations);
    }
  };
  s.done = (async () => {
    const r = await fetch(url, { signal: s.abort.signal, headers: { accept: 'text/event-stream' } });
    s.status = r.status;
    if (!r.ok) throw new Error(`GET ${url}: ${r.status}`);
    const decoder = new TextDecoder();
    let buf = '';
    for await (const chunk of r.body) {
      buf += decoder.decode(chunk, { stream: true }).replace(/\r\n?/g, '\n');
      let i;
      while ((i = buf.indexOf('\n\n')) >= 0) {
        const block = buf.slice(0, i);
        buf = buf.slice(i + 2);
        let event = 'message', data = [];
        for (const line of block.split('\n')) {
          if (line.startsWith(':')) { s.keepalives++; continue; }
          const colon = line.indexOf(':');
          const field = colon < 0 ? line : line.slice(0, colon);
          const value = colon < 0 ? '' : line.slice(colon + 1).replace(/^ /, '');
          if (field === 'event') event = value;
          else if (field === 'data') data.push(value);
        }
        if (data.length) handle(event, data.join('\n'));
      }
    }
  })().catch((e) => { if (e.name !== 'AbortError') s.error = e.message; });
  return s;
}

// ---- a take's clip keys, from the .glb itself --------------------------------------------------
async function takeKeys(url) {
  const b = Buffer.from(await (await fetch(url)).arrayBuffer());
  const jsonLength = b.readUInt32LE(12);
  const json = JSON.parse(b.subarray(20, 20 + jsonLength).toString('utf8'));
  const bin = b.subarray(20 + jsonLength + 8);
  const read = (index) => {
    const a = json.accessors[index], view = json.bufferViews[a.bufferView];
    const n = { SCALAR: 1, VEC3: 3, VEC4: 4 }[a.type];
    if (a.componentType !== 5126) throw new Error(`take accessor ${index}: componentType ${a.componentType}, expected float`);
    const offset = (view.byteOffset ?? 0) + (a.byteOffset ?? 0), stride = view.byteStride ?? 4 * n;
    return Array.from({ length: a.count }, (_, k) => Array.from({ length: n }, (_, c) => bin.readFloatLE(offset + k * stride + 4 * c)));
  };
  const anim = json.animations?.[0];
  if (!anim) return null;
  const rotations = {};  // node name -> {times, values}
  for (const c of anim.channels) {
    if (c.target.path !== 'rotation') continue;
    const sampler = anim.samplers[c.sampler];
    rotations[json.nodes[c.target.node].name] = { times: read(sampler.input).map((r) => r[0]), values: read(sampler.output) };
  }
  return rotations;
}

// ---- the page ---------------------------------------------------------------------------------
const userDataDir = await mkdtemp(join(tmpdir(), 'handrig-chromium-'));
let context, subscriber = null, exitCode = 1;
const state = () => page.evaluate(() => {
  const v = window.handrigViewer;
  return v && { ready: v.ready, error: v.error, poses: v.poses, live: v.live, take: v.take };
});
let page;
async function waitFor(what, predicate, arg, ms = timeoutMs - (Date.now() - started)) {
  try {
    await page.waitForFunction(predicate, arg, { timeout: Math.max(1000, ms), polling: 100 });
  } catch (e) {
    const s = await state().catch(() => null);
    throw new Error(`timed out after ${((Date.now() - started) / 1000).toFixed(1)} s waiting for ${what}; viewer state: ${JSON.stringify(s)}`);
  }
  const err = await page.evaluate(() => window.handrigViewer?.error ?? null);
  if (err) throw new Error(`viewer error: ${err}`);
}

try {
    if (check.live) {
    // At the source's full rate (no ?rate) and before the page opens, so that it sees every
    // pose the page can get, whatever rate the page asks for (a decimated stream is a subset).
    const liveUrl = new URL(base + '/live');
    if (check.stream_rate) liveUrl.searchParams.set('rate', String(check.stream_rate));
    subscriber = subscribe(liveUrl.href);
  }
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    viewport: { width: check.width ?? 1024, height: check.height ?? 768 },
    // WebGL without a GPU: ANGLE on SwiftShader (Chromium no longer falls back to it by itself).
    args: ['--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--disable-background-timer-throttling',
           '--disable-renderer-backgrounding', '--disable-backgrounding-occluded-windows'],
    timeout: 60000,
  });
  out.browser = context.browser()?.version() ?? null;
  page = context.pages()[0] ?? (await context.newPage());
  page.on('console', (m) => {
    if (m.type() === 'error') out.console_errors.push(m.text());
    if (process.env.HANDRIG_SERVE_CHECK_VERBOSE) console.error(`[page ${m.type()}] ${m.text()}`);
  });
  page.on('pageerror', (e) => { out.page_errors.push(e.message); console.error(`[page error] ${e.message}`); });
  page.on('requestfailed', (r) => {
    const failure = r.failure()?.errorText ?? '';
    if (!failure.includes('ERR_ABORTED')) out.console_errors.push(`request failed: ${r.url()} ${failure}`);
  });

  await page.goto(out.url, { timeout: timeoutMs });
  await waitFor('window.handrigViewer.ready', () => window.handrigViewer?.ready === true || !!window.handrigViewer?.error);
  out.ready = true;
  if (check.landmarks !== undefined) await page.evaluate((v) => window.handrigViewer.setLandmarksVisible(v), !!check.landmarks);
  const info = await page.evaluate(() => {
    const v = window.handrigViewer;
    return { model: v.model, kind: v.kind, url: v.url, skinnedMesh: v.skinnedMesh, vertices: v.vertices,
             boneNames: v.boneNames, landmarks: v.landmarks, webgl: v.webgl, rest: v.restRotations(),
             drawn: v.drawnFraction(), live: v.live };
  });
  Object.assign(out, { model: info.model, kind: info.kind, model_url: info.url, skinned_mesh: info.skinnedMesh,
                       vertex_count: info.vertices, bone_count: info.boneNames.length, bone_names: info.boneNames,
                       landmark_count: info.landmarks.count, landmarks: info.landmarks, webgl: info.webgl,
                       drawn_fraction: info.drawn });
  const rest = info.rest;
  const angleFromRest = (rotations) => Math.max(0, ...rotations.map((q, i) => quatAngleDeg(q, rest[i])));

  if (check.live) {
    if (!info.live.available) throw new Error(`the viewer offers no live stream for ${info.model} (GET /models live: ${JSON.stringify(info.live.state)})`);
    const want = check.poses ?? 30;
    // Fewer poses than asked for are reported, not failed, when the source ends first.
    await waitFor(`${want} live poses applied`, (n) => {
      const v = window.handrigViewer;
      return v.poses >= n || v.live.ended || v.live.state === 'live unavailable';
    }, want);
    const liveState = await page.evaluate(() => window.handrigViewer.live.state);
    if (liveState === 'live unavailable') throw new Error(`the page's EventSource could not open GET /live (closed by the browser); node's subscriber: status ${subscriber.status}, ${subscriber.received} poses, ended ${subscriber.ended}${subscriber.error ? ', ' + subscriber.error : ''}`);
    // Let the node subscriber catch up with the page's newest pose.
    const newest = await page.evaluate(() => window.handrigViewer.lastPose?.seq ?? -1);
    for (let i = 0; i < 50 && !(subscriber.last_seq >= newest) && !subscriber.ended && !subscriber.error; ++i) await sleep(100);
    const page_ = await page.evaluate(() => {
      const v = window.handrigViewer;
      return { poses: v.poses, history: v.history, lastPose: v.lastPose, live: v.live, now: v.boneRotations() };
    });
    out.poses_applied = page_.poses;
    const { hello: pageHello, ...live } = page_.live;
    out.live = { ...live, hello_joints: pageHello?.joints ?? null, last_seq: page_.lastPose?.seq ?? null };
    out.stream = { url: subscriber.url, status: subscriber.status, hello: subscriber.hello, received: subscriber.received,
                   first_seq: subscriber.first_seq, last_seq: subscriber.last_seq, ended: subscriber.ended,
                   keepalives: subscriber.keepalives, error: subscriber.error };
    const joints = subscriber.hello?.joints ?? pageHello?.joints ?? [];
    const skinIndex = joints.map((n) => info.boneNames.indexOf(n));
    let maxDiff = null;
    out.history = page_.history.length;
    for (const h of page_.history) {
      const sent = subscriber.poses.get(h.seq);
      if (!sent) {
        if (out.unmatched_seqs.length < 20) out.unmatched_seqs.push(h.seq);
        continue;
      }
      out.matched++;
      joints.forEach((_, j) => {
        const got = skinIndex[j] >= 0 ? h.rotations[skinIndex[j]] : null;
        const d = got ? quatDiff(got, sent.slice(4 * j, 4 * j + 4)) : Infinity;
        maxDiff = Math.max(maxDiff ?? 0, d);
      });
    }
    out.max_abs_diff = maxDiff;
    out.max_angle_deg = Math.max(0, angleFromRest(page_.now), ...page_.history.map((h) => angleFromRest(h.rotations)));
  }

  if (check.take) {
    const t0 = await page.evaluate(() => window.handrigViewer.take);
    if (!t0) throw new Error(`${info.model} has no take clip (query ${check.query})`);
    await page.evaluate(() => window.handrigViewer.setTakePlaying(true));
    const a = await page.evaluate(() => ({ time: window.handrigViewer.take.time, frames: window.handrigViewer.frames }));
    await sleep(1000);
    const b = await page.evaluate(() => ({ time: window.handrigViewer.take.time, frames: window.handrigViewer.frames, rot: window.handrigViewer.boneRotations() }));
    await page.evaluate(() => window.handrigViewer.setTakePlaying(false));
    const paused = await page.evaluate(() => window.handrigViewer.take.time);
    await sleep(300);
    const stillPaused = await page.evaluate(() => window.handrigViewer.take.time);
    // Seek to key times and compare the bones with the clip's own keys.
    const keys = await takeKeys(new URL(info.url, base + '/').href);
    const names = Object.keys(keys ?? {});
    const times = names.length ? keys[names[0]].times : [];
    const picks = times.length > 2 ? [1, 0.25, 0.5, 0.75].map((f) => Math.min(times.length - 2, Math.max(1, Math.round(f * (times.length - 1))))) : [];
    let maxDiff = null, maxAngle = angleFromRest(b.rot);
    for (const k of [...new Set(picks)]) {
      const rot = await page.evaluate((t) => { window.handrigViewer.seekTake(t); return window.handrigViewer.boneRotations(); }, times[k]);
      maxAngle = Math.max(maxAngle, angleFromRest(rot));
      for (const name of names) {
        const i = info.boneNames.indexOf(name);
        const track = keys[name];
        if (track.times[k] !== times[k]) continue;  // tracks with other key times are not compared
        const d = i >= 0 ? quatDiff(rot[i], track.values[k]) : Infinity;
        maxDiff = Math.max(maxDiff ?? 0, d);
      }
    }
    out.take = { ...t0, time_before: a.time, time_after: b.time, advanced: b.time !== a.time && b.frames > a.frames,
                 paused_holds: paused === stillPaused, keys_checked: [...new Set(picks)].length, tracks_checked: names.length,
                 max_abs_diff: maxDiff };
    out.max_angle_deg = Math.max(out.max_angle_deg, maxAngle);
    await page.evaluate(() => window.handrigViewer.setTakePlaying(true));
  }

  if (check.screenshot) {
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await page.screenshot({ path: check.screenshot });
  }
  out.poses_applied = await page.evaluate(() => window.handrigViewer.poses);
  const err = await page.evaluate(() => window.handrigViewer.error);
  if (err) throw new Error(`viewer error: ${err}`);
  if (out.page_errors.length) throw new Error(`page error: ${out.page_errors[0]}`);
  out.ok = true;
  exitCode = 0;
} catch (e) {
  out.error = e.message;
  console.error(`serve_check: ${e.message}`);
} finally {
  out.elapsed_s = (Date.now() - started) / 1000;
  subscriber?.abort.abort();
  if (context) await context.close().catch(() => {});
  await rm(userDataDir, { recursive: true, force: true });
  await writeFile(outFile, JSON.stringify(out, null, 1) + '\n');
}
process.exit(exitCode);
