#!/usr/bin/env node
// Browser test of a reldyn replay folder (replay.html + replay.js + replay_data.js), in Debian's
// Chromium, headless, software WebGL, no network. See docs/replay.md, section "Testing".
//
//   node tests/replay/replay_browser_test.mjs DIR [--expected FILE.json]
//        [--a-tip X,Y,Z --b-tip X,Y,Z] [--t 5] [--tol 0.001] [--status ok|failed]
//        [--slider-t T] [--chromium /usr/bin/chromium] [--web DIR] [--screenshot FILE.png]
//        [--page replay.html] [--timeout 120]
//
// Checks, in order: the page (DIR/replay.html, or --page, e.g. replay_<run>.html) and the scripts
// it loads exist; it loads from file://DIR/PAGE?t=T&probe=1 with no console error,
// no page error, no failed load and no request other than file:/data:; it opens paused at t = T;
// #probe holds {"t", "A_tip", "B_tip", ...} with the tips as drawn within --tol (m) of the
// expected positions; the status banner says ok / failed as expected (if given); a screenshot at
// T shows both arms: in the projected regions of each arm's bodies, pixels differ from the same
// view with that arm hidden; moving the slider (an input event) changes the drawn pose; clicking
// a plot seeks to its time; play advances the time and pause stops it.
// Prints one line, "replay browser test: PASS ..." (exit 0) or "replay browser test: FAIL: why"
// (exit 1; exit 2 for bad arguments).

import { createRequire } from 'node:module';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { inflateSync } from 'node:zlib';

const here = dirname(fileURLToPath(import.meta.url));
const PREFIX = 'replay browser test:';

function usage(msg) {
  console.log(`${PREFIX} FAIL: ${msg} (usage: node replay_browser_test.mjs DIR [--expected FILE.json] [--a-tip X,Y,Z --b-tip X,Y,Z] [--t 5] [--tol 0.001] [--status ok|failed] [--slider-t T] [--chromium PATH] [--web DIR] [--screenshot FILE.png] [--page PAGE.html] [--timeout S])`);
  process.exit(2);
}

function parseArgs(argv) {
  const o = {};
  const vec = (s, name) => {
    const v = String(s).split(',').map(Number);
    if (v.length !== 3 || v.some((x) => !Number.isFinite(x))) usage(`${name} needs X,Y,Z`);
    return v;
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const next = () => {
      if (i + 1 >= argv.length) usage(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--dir') o.dir = next();
    else if (a === '--expected') o.expected = next();
    else if (a === '--a-tip') o.aTip = vec(next(), a);
    else if (a === '--b-tip') o.bTip = vec(next(), a);
    else if (a === '--t') o.t = Number(next());
    else if (a === '--tol') o.tol = Number(next());
    else if (a === '--status') o.status = next();
    else if (a === '--slider-t') o.sliderT = Number(next());
    else if (a === '--chromium') o.chromium = next();
    else if (a === '--web') o.web = next();
    else if (a === '--screenshot') o.screenshot = next();
    else if (a === '--page') o.page = next();
    else if (a === '--timeout') o.timeout = Number(next());
    else if (a === '-h' || a === '--help') usage('help');
    else if (a.startsWith('--')) usage(`unknown option ${a}`);
    else if (!o.dir) o.dir = a;
    else usage(`unexpected argument ${a}`);
  }
  if (!o.dir) usage('no replay folder given');
  o.dir = resolve(o.dir);
  if (!o.expected && existsSync(join(o.dir, 'expected.json')) && !o.aTip) o.expected = join(o.dir, 'expected.json');
  if (o.expected) {
    let e;
    try {
      e = JSON.parse(readFileSync(o.expected, 'utf8'));
    } catch (err) {
      usage(`cannot read ${o.expected}: ${err.message}`);
    }
    if (o.aTip === undefined && e.A_tip) o.aTip = e.A_tip;
    if (o.bTip === undefined && e.B_tip) o.bTip = e.B_tip;
    if (o.t === undefined && Number.isFinite(e.t)) o.t = e.t;
    if (o.tol === undefined && Number.isFinite(e.tolerance)) o.tol = e.tolerance;
    if (o.status === undefined && typeof e.status_ok === 'boolean') o.status = e.status_ok ? 'ok' : 'failed';
  }
  if (!o.aTip || !o.bTip) usage('no expected tip positions (--expected FILE.json or --a-tip/--b-tip)');
  o.t = o.t === undefined ? 5 : o.t;
  o.tol = o.tol === undefined ? 0.001 : o.tol;
  o.timeout = o.timeout === undefined ? 120 : o.timeout;
  o.page = o.page || 'replay.html';
  if (!Number.isFinite(o.t) || !Number.isFinite(o.tol) || !(o.timeout > 0)) usage('--t, --tol and --timeout take numbers');
  if (o.status !== undefined && o.status !== 'ok' && o.status !== 'failed') usage('--status is ok or failed');
  o.chromium = o.chromium || process.env.CHROMIUM || '/usr/bin/chromium';
  o.web = resolve(o.web || process.env.RELDYN_WEB_DIR || join(here, '..', '..', 'web'));
  return o;
}

// --- a PNG decoder for Chromium's screenshots (8-bit RGB or RGBA, not interlaced)
function decodePng(buf) {
  if (buf.readUInt32BE(0) !== 0x89504e47) throw new Error('screenshot is not a PNG');
  let off = 8;
  let w = 0;
  let h = 0;
  let ctype = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('ascii', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      w = data.readUInt32BE(0);
      h = data.readUInt32BE(4);
      const depth = data[8];
      ctype = data[9];
      if (depth !== 8 || (ctype !== 2 && ctype !== 6) || data[12] !== 0) throw new Error(`unsupported PNG (depth ${depth}, colour type ${ctype}, interlace ${data[12]})`);
    } else if (type === 'IDAT') idat.push(data);
    else if (type === 'IEND') break;
    off += 12 + len;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const bpp = ctype === 6 ? 4 : 3;
  const stride = w * bpp;
  const out = Buffer.alloc(w * h * 3);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < h; y++) {
    const f = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? line[x - bpp] : 0;
      const b = prev[x];
      const c = x >= bpp ? prev[x - bpp] : 0;
      let v = line[x];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c;
        const pa = Math.abs(p - a);
        const pb = Math.abs(p - b);
        const pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      line[x] = v & 255;
    }
    for (let x = 0; x < w; x++) {
      out[(y * w + x) * 3] = line[x * bpp];
      out[(y * w + x) * 3 + 1] = line[x * bpp + 1];
      out[(y * w + x) * 3 + 2] = line[x * bpp + 2];
    }
    prev = line;
  }
  return { w, h, px: out };
}

const dist3 = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const html = join(o.dir, o.page);
  if (!existsSync(html)) throw new Error(`${html} does not exist`);
  // the page's scripts (replay_data.js or replay_<run>_data.js, and replay.js) beside it
  const scripts = [...readFileSync(html, 'utf8').matchAll(/<script src="([^"]+)"/g)].map((m) => m[1]);
  if (!scripts.includes('replay.js')) throw new Error(`${html} does not load replay.js`);
  for (const f of scripts) {
    if (!existsSync(join(o.dir, f))) throw new Error(`${join(o.dir, f)} does not exist`);
  }
  if (!existsSync(o.chromium)) throw new Error(`no Chromium at ${o.chromium} (apt-get install chromium, or --chromium PATH)`);
  let puppeteer;
  try {
    const require = createRequire(join(o.web, 'package.json'));
    puppeteer = require('puppeteer-core');
  } catch (err) {
    throw new Error(`puppeteer-core not found under ${o.web}/node_modules (run npm ci in web/): ${err.message}`);
  }

  const problems = []; // console errors, page errors, failed loads, network requests
  let browser = null;
  const watchdog = setTimeout(() => {
    console.log(`${PREFIX} FAIL: timed out after ${o.timeout} s`);
    try {
      if (browser && browser.process()) browser.process().kill('SIGKILL');
    } catch {
      /* already gone */
    }
    process.exit(1);
  }, o.timeout * 1000);

  try {
    browser = await puppeteer.launch({
      executablePath: o.chromium,
      headless: true, // --headless=new
      timeout: 60000,
      protocolTimeout: 60000,
      args: [
        '--no-sandbox',
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
        '--ignore-gpu-blocklist',
        '--disable-dev-shm-usage',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-domain-reliability',
        '--no-first-run',
        '--no-default-browser-check',
        '--allow-file-access-from-files',
      ],
    });
    const page = await browser.newPage();
    await page.setViewport({ width: 1280, height: 860, deviceScaleFactor: 1 });
    page.setDefaultTimeout(30000);
    page.on('console', (msg) => {
      if (msg.type() === 'error') problems.push(`console error: ${msg.text()}`);
    });
    page.on('pageerror', (err) => problems.push(`page error: ${err.message || err}`));
    const blocked = new Set();
    page.on('requestfailed', (req) => {
      if (!blocked.has(req.url())) problems.push(`failed to load ${req.url()}: ${req.failure() ? req.failure().errorText : '?'}`);
    });
    await page.setRequestInterception(true);
    page.on('request', (req) => {
      const u = req.url();
      if (/^(file|data|blob|about):/.test(u)) req.continue();
      else {
        problems.push(`network request to ${u}`);
        blocked.add(u);
        req.abort();
      }
    });
    const check = (where) => {
      if (problems.length) throw new Error(`${where}: ${problems[0]}${problems.length > 1 ? ` (+${problems.length - 1} more)` : ''}`);
    };

    const url = `${pathToFileURL(html).href}?t=${o.t}&probe=1`;
    await page.goto(url, { waitUntil: 'load', timeout: 60000 });
    // wait for the viewer (or its error message), failing at once on a page or console error
    for (const t0 = Date.now(); ; ) {
      check('loading the page');
      const state = await page.evaluate(() => (document.body && document.body.dataset.ready === '1') || !!document.querySelector('.fatal'));
      if (state) break;
      if (Date.now() - t0 > 60000) throw new Error('the viewer did not become ready within 60 s');
      await new Promise((r) => setTimeout(r, 100));
    }
    check('loading the page');
    const fatal = await page.$eval('.fatal', (e) => e.textContent).catch(() => null);
    if (fatal) throw new Error(`the page shows an error: ${fatal}`);
    const info = await page.evaluate(() => ({
      range: window.reldynReplay.range,
      time: window.reldynReplay.time,
      playing: window.reldynReplay.playing,
      status: document.getElementById('status').className,
      outcome: document.getElementById('outcome').textContent,
      webgl: !!window.reldynReplay.scene.renderer.getContext(),
    }));
    const tOpen = Math.min(info.range[1], Math.max(info.range[0], o.t));
    if (Math.abs(info.time - tOpen) > 1e-9) throw new Error(`opened at t = ${info.time}, not ${tOpen}`);
    await new Promise((r) => setTimeout(r, 300));
    const still = await page.evaluate(() => [window.reldynReplay.time, window.reldynReplay.playing]);
    if (still[1] || Math.abs(still[0] - tOpen) > 1e-9) throw new Error(`not paused at t = ${tOpen} after opening (t = ${still[0]}, playing = ${still[1]})`);
    if (o.status === 'ok' && !/\bok\b/.test(info.status)) throw new Error(`banner does not show the run as ok (class "${info.status}", "${info.outcome}")`);
    if (o.status === 'failed' && !/\bbad\b/.test(info.status)) throw new Error(`banner does not show the run as failed (class "${info.status}", "${info.outcome}")`);

    // probe: tips as drawn
    const readProbe = () => page.$eval('#probe', (e) => e.textContent);
    const probe = JSON.parse(await readProbe());
    if (Math.abs(probe.t - tOpen) > 1e-9) throw new Error(`#probe is for t = ${probe.t}, not ${tOpen}`);
    for (const k of ['A_tip', 'B_tip']) {
      if (!Array.isArray(probe[k]) || probe[k].length !== 3 || probe[k].some((x) => !Number.isFinite(x))) throw new Error(`#probe.${k} is not [x, y, z]: ${JSON.stringify(probe[k])}`);
    }
    const errA = dist3(probe.A_tip, o.aTip);
    const errB = dist3(probe.B_tip, o.bTip);
    if (errA > o.tol) throw new Error(`A_tip drawn at ${JSON.stringify(probe.A_tip)}, expected ${JSON.stringify(o.aTip)}: ${(errA * 1000).toFixed(3)} mm off (tolerance ${(o.tol * 1000).toFixed(3)} mm)`);
    if (errB > o.tol) throw new Error(`B_tip drawn at ${JSON.stringify(probe.B_tip)}, expected ${JSON.stringify(o.bTip)}: ${(errB * 1000).toFixed(3)} mm off (tolerance ${(o.tol * 1000).toFixed(3)} mm)`);

    // screenshot: both arms drawn where they project
    const shot = async () => decodePng(Buffer.from(await page.screenshot({ type: 'png' })));
    const full = await page.screenshot({ type: 'png' });
    if (o.screenshot) writeFileSync(o.screenshot, full);
    const img = decodePng(Buffer.from(full));
    const samplePoints = (pts) => {
      // the bodies' origins and the midpoints between consecutive ones (inside the links)
      const out = [];
      for (let i = 0; i < pts.length; i++) {
        if (!out.some((q) => dist3(q, pts[i]) < 0.01)) out.push(pts[i]);
        if (i + 1 < pts.length && dist3(pts[i], pts[i + 1]) > 0.02) out.push(pts[i].map((v, k) => (v + pts[i + 1][k]) / 2));
      }
      return out;
    };
    const regions = {};
    for (const key of ['A', 'B']) {
      const pts = samplePoints([probe[`${key}_base`], ...probe[`${key}_bodies`], probe[`${key}_tip`]].filter(Boolean));
      regions[key] = await page.evaluate((p) => p.map((q) => window.reldynReplay.project(q)), pts);
    }
    const canvasRect = await page.evaluate(() => {
      const r = window.reldynReplay.scene.renderer.domElement.getBoundingClientRect();
      return [r.left, r.top, r.right, r.bottom];
    });
    const R = 5; // boxes of 11 x 11 px around each projected point
    const boxes = (key) =>
      regions[key]
        .filter((p) => p.inside && p.x - R >= canvasRect[0] && p.y - R >= canvasRect[1] && p.x + R < canvasRect[2] && p.y + R < canvasRect[3])
        .map((p) => [Math.round(p.x), Math.round(p.y)]);
    const differing = (a, b, bx) => {
      let n = 0;
      let total = 0;
      for (const [cx, cy] of bx) {
        for (let y = cy - R; y <= cy + R; y++) {
          for (let x = cx - R; x <= cx + R; x++) {
            const i = (y * a.w + x) * 3;
            total++;
            if (Math.max(Math.abs(a.px[i] - b.px[i]), Math.abs(a.px[i + 1] - b.px[i + 1]), Math.abs(a.px[i + 2] - b.px[i + 2])) > 24) n++;
          }
        }
      }
      return [n, total];
    };
    // the background of each arm: the same view with that arm hidden (floor, torso, grid, ...)
    const armPx = {};
    for (const key of ['A', 'B']) {
      const bx = boxes(key);
      if (bx.length < 2) throw new Error(`arm ${key} is not in view: ${bx.length} of ${regions[key].length} sample points project into the 3D view`);
      await page.evaluate((k) => window.reldynReplay.setArmVisible(k, false), key);
      const bg = await shot();
      await page.evaluate((k) => window.reldynReplay.setArmVisible(k, true), key);
      const [n, total] = differing(img, bg, bx);
      armPx[key] = [n, total];
      if (n < 0.3 * total) throw new Error(`arm ${key} not visible in the screenshot at t = ${tOpen}: ${n} of ${total} pixels in its projected region differ from the view without it`);
    }
    // the 3D view is not blank: pixels unlike the scene's background colour
    const bgc = await page.evaluate(() => window.reldynReplay.background);
    const bgRgb = [1, 3, 5].map((k) => parseInt(bgc.slice(k, k + 2), 16));
    let nonBg = 0;
    let nAll = 0;
    for (let y = Math.ceil(canvasRect[1]); y < Math.floor(canvasRect[3]); y += 2) {
      for (let x = Math.ceil(canvasRect[0]); x < Math.floor(canvasRect[2]); x += 2) {
        const i = (y * img.w + x) * 3;
        nAll++;
        if (Math.max(Math.abs(img.px[i] - bgRgb[0]), Math.abs(img.px[i + 1] - bgRgb[1]), Math.abs(img.px[i + 2] - bgRgb[2])) > 12) nonBg++;
      }
    }
    if (nonBg < 0.02 * nAll) throw new Error(`the 3D view is nearly blank (${((100 * nonBg) / nAll).toFixed(1)} % non-background pixels)`);

    // the slider drives the same path: move it, the drawn pose changes
    let t2 = o.sliderT;
    if (t2 === undefined || !Number.isFinite(t2)) {
      const [r0, r1] = info.range;
      t2 = tOpen + 0.25 * (r1 - r0) <= r1 ? tOpen + 0.25 * (r1 - r0) : tOpen - 0.25 * (r1 - r0);
    }
    await page.evaluate((tt) => {
      const s = document.getElementById('slider');
      s.value = String(tt);
      s.dispatchEvent(new Event('input', { bubbles: true }));
    }, t2);
    const probe2 = JSON.parse(await readProbe());
    if (Math.abs(probe2.t - t2) > 1e-6) throw new Error(`after moving the slider to ${t2}, #probe is for t = ${probe2.t}`);
    let moved = Math.max(dist3(probe.A_tip, probe2.A_tip), dist3(probe.B_tip, probe2.B_tip));
    for (const key of ['A', 'B']) {
      probe[`${key}_bodies`].forEach((p, i) => {
        moved = Math.max(moved, dist3(p, probe2[`${key}_bodies`][i]));
      });
    }
    if (!(moved > 0.001)) throw new Error(`moving the slider from t = ${tOpen} to ${t2} did not change the drawn pose (max motion ${(moved * 1000).toFixed(3)} mm)`);
    const shot2 = await shot();
    const [nChanged] = differing(img, shot2, [...boxes('A'), ...boxes('B')]);
    if (nChanged === 0) throw new Error(`moving the slider to ${t2} changed the probe but not the picture`);

    // clicking a plot seeks there
    let plotNote = 'no plots';
    const over = await page.$('.u-over');
    if (over) {
      const box = await over.boundingBox();
      const fx = 0.3;
      const want = await page.evaluate((f) => {
        const u = window.reldynReplay.plots.panels[0].u;
        const [r0, r1] = window.reldynReplay.range;
        return Math.min(r1, Math.max(r0, u.posToVal(f * u.over.getBoundingClientRect().width, 'x')));
      }, fx);
      await page.mouse.click(box.x + fx * box.width, box.y + box.height / 2);
      const got = await page.evaluate(() => window.reldynReplay.time);
      if (!(Math.abs(got - want) < 0.02 * (info.range[1] - info.range[0]) + 1e-6)) throw new Error(`clicking the first plot at t = ${want.toFixed(3)} seeked to ${got}`);
      plotNote = `plot click seeked to t=${got.toFixed(2)}`;
    }
    // play / pause
    await page.evaluate(() => {
      window.reldynReplay.seek(window.reldynReplay.range[0]);
      window.reldynReplay.setSpeed(1);
    });
    const tPlay = await page.evaluate(() => window.reldynReplay.time);
    await page.click('#play');
    await new Promise((r) => setTimeout(r, 700));
    await page.click('#play');
    const [tAfter, playingAfter] = await page.evaluate(() => [window.reldynReplay.time, window.reldynReplay.playing]);
    if (info.range[1] > info.range[0] && !(tAfter > tPlay + 0.05)) throw new Error(`play did not advance the time (t = ${tPlay} -> ${tAfter} in 0.7 s)`);
    if (playingAfter) throw new Error('pause did not stop the playback');
    check('running the page');

    clearTimeout(watchdog);
    await browser.close();
    browser = null;
    console.log(
      `${PREFIX} PASS ${o.dir} t=${tOpen}: A_tip ${(errA * 1000).toFixed(3)} mm, B_tip ${(errB * 1000).toFixed(3)} mm off (tol ${(o.tol * 1000).toFixed(1)} mm); ` +
        `arm pixels A ${armPx.A[0]}/${armPx.A[1]}, B ${armPx.B[0]}/${armPx.B[1]}; banner "${info.outcome}"; ` +
        `slider to t=${t2.toFixed(3)} moved the pose ${(moved * 1000).toFixed(1)} mm; ${plotNote}; play advanced ${(tAfter - tPlay).toFixed(2)} s; no console error`,
    );
  } finally {
    if (browser) {
      const proc = browser.process();
      await Promise.race([browser.close().catch(() => {}), new Promise((r) => setTimeout(r, 5000))]);
      try {
        if (proc && proc.exitCode === null) proc.kill('SIGKILL');
      } catch {
        /* gone */
      }
    }
    clearTimeout(watchdog);
  }
}

main().then(
  () => process.exit(0),
  (err) => {
    console.log(`${PREFIX} FAIL: ${String(err && err.message ? err.message : err).split('\n')[0]}`);
    process.exit(1);
  },
);
