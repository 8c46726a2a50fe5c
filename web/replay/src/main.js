// reldyn replay viewer: reads window.RELDYN_REPLAY (set by replay_data.js, format in
// docs/replay.md) and draws the run. Built into one IIFE (replay.js) so that replay.html works
// from a file:// URL with no network.

import uplotCss from 'uplot/dist/uPlot.min.css';
import css from './style.css';
import { locate, validate } from './data.js';
import { Plots } from './plots.js';
import { BACKGROUND, ReplayScene } from './scene.js';

const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4];

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function injectCss(text) {
  const s = document.createElement('style');
  s.textContent = text;
  document.head.appendChild(s);
}

function showFatal(app, title, lines) {
  app.innerHTML = '';
  const box = el('div', { class: 'fatal' }, el('h1', { text: title }));
  const ul = el('ul');
  for (const l of lines) ul.append(el('li', { text: l }));
  box.append(ul);
  app.append(box);
  // a console error makes the browser test fail with the reason
  console.error(`reldyn replay: ${title}: ${lines.join('; ')}`);
}

function fmtT(t) {
  return `${t.toFixed(3)} s`;
}

function start() {
  injectCss(uplotCss + '\n' + css);
  let app = document.getElementById('app');
  if (!app) {
    app = el('div', { id: 'app' });
    document.body.appendChild(app);
  }
  const params = new URLSearchParams(location.search);
  const probe = params.get('probe') === '1';

  const model = validate(window.RELDYN_REPLAY);
  for (const w of model.warnings) console.warn(`reldyn replay: ${w}`);
  if (model.errors.length) {
    showFatal(app, 'This replay cannot be shown: its data is not valid', model.errors.slice(0, 12));
    return;
  }
  const data = model.data;
  const t0 = model.t[0];
  const t1 = model.t[model.N - 1];
  document.title = `${data.title || 'run'} — reldyn replay`;

  // --- layout
  const st = model.status;
  const statusClass = st.ok ? 'ok' : st.known ? 'bad' : 'unknown';
  const statusText = st.text || (st.ok ? 'completed' : st.known ? 'FAILED' : 'outcome unknown');
  const banner = el(
    'header',
    { id: 'status', class: `banner ${statusClass}` },
    el('span', { class: 'title', text: data.title || 'reldyn run' }),
    el('span', { class: 'outcome', id: 'outcome', text: statusText }),
  );
  if (data.source) banner.append(el('span', { class: 'source', text: data.source === 'robot' ? 'robot log' : data.source === 'sim' ? 'simulation' : String(data.source) }));
  if (Array.isArray(data.info)) {
    const info = el('span', { class: 'info' });
    for (const kv of data.info) if (Array.isArray(kv) && kv.length >= 2) info.append(el('span', { class: 'kv' }, el('b', { text: `${kv[0]}: ` }), String(kv[1])));
    banner.append(info);
  }

  const view = el('div', { id: 'view' });
  const hud = el('div', { class: 'hud' });
  const hudTime = el('div', { class: 'hud-time' });
  const hudContact = el('div', { class: 'hud-contact' });
  const hudForce = el('div', { class: 'hud-force' });
  hud.append(hudTime, hudContact, hudForce);

  const legend = el('div', { class: 'legend' });
  const toggles = {};
  const addToggle = (key, text, swatch) => {
    const cb = el('input', { type: 'checkbox', id: `show-${key}` });
    cb.checked = true;
    toggles[key] = cb;
    const lab = el('label', { for: `show-${key}` }, cb, swatch ? el('span', { class: 'sw', style: `background:${swatch}` }) : '', text);
    legend.append(lab);
  };
  addToggle('frames', 'frames {2}, {3}' + (model.overlays.frame3_desired_rel ? ', desired {3} (faint)' : ''), null);
  if (model.overlays.ft) addToggle('forces', 'forces: F/T reading' + (model.overlays.operator ? ', operator' : '') + (model.overlays.collision ? ', collision' : ''), '#e0157a');
  else if (model.overlays.operator || model.overlays.collision) addToggle('forces', 'forces', '#00897b');
  addToggle('labels', 'labels', null);
  const legendNotes = el('div', { class: 'legend-notes' });
  if (model.overlays.ft || model.overlays.operator || model.overlays.collision) legendNotes.append(el('div', { class: 'note', text: 'forces on the robot, arrow head at the point:' }));
  if (model.overlays.ft) legendNotes.append(el('div', {}, el('span', { class: 'sw', style: 'background:#e0157a' }), 'F/T reading at B\'s sensor'));
  if (model.overlays.operator) legendNotes.append(el('div', {}, el('span', { class: 'sw', style: 'background:#00897b' }), 'operator'));
  if (model.overlays.collision) legendNotes.append(el('div', {}, el('span', { class: 'sw', style: 'background:#f2a900' }), 'collision'));
  if (model.overlays.contact) legendNotes.append(el('div', {}, el('span', { class: 'sw', style: 'background:#22b14c' }), 'tool in contact'));
  legendNotes.append(el('div', { class: 'scale', text: `arrows: ${(model.overlays.force_scale * 100).toPrecision(3)} cm per N` }));
  legend.append(legendNotes);

  const btnReset = el('button', { type: 'button', title: 'reset the camera', text: 'reset view' });
  const btnPng = el('button', { type: 'button', title: 'save the 3D view as a PNG', text: 'save PNG' });
  const viewButtons = el('div', { class: 'view-buttons' }, btnReset, btnPng);
  view.append(hud, legend, viewButtons);

  const btnPlay = el('button', { type: 'button', id: 'play', class: 'play', title: 'play / pause (space)', text: '▶' });
  const slider = el('input', { type: 'range', id: 'slider', min: String(t0), max: String(t1), step: 'any', value: String(t0), 'aria-label': 'time' });
  const ticks = el('div', { class: 'ticks' });
  const sliderBox = el('div', { class: 'slider-box' }, slider, ticks);
  const timeLabel = el('span', { class: 'time', id: 'time' });
  const speed = el('select', { id: 'speed', title: 'playback speed' });
  for (const s of SPEEDS) {
    const o = el('option', { value: String(s), text: `${s}×` });
    if (s === 1) o.selected = true;
    speed.append(o);
  }
  const controls = el('div', { class: 'controls' }, btnPlay, sliderBox, timeLabel, speed);
  const plotsBox = el('div', { id: 'plots' });
  app.append(banner, view, controls, plotsBox);
  let probeEl = null;
  if (probe) {
    probeEl = el('pre', { id: 'probe' });
    app.append(probeEl);
  }

  for (const e of model.events) {
    if (t1 <= t0 || e.t < t0 || e.t > t1) continue;
    const m = el('div', { class: `tick ${e.level}`, title: `${e.t.toFixed(3)} s: ${e.text}` });
    m.style.left = `${(100 * (e.t - t0)) / (t1 - t0)}%`;
    m.addEventListener('click', () => seek(e.t));
    ticks.append(m);
  }

  // --- scene
  let scene;
  try {
    scene = new ReplayScene(view, model);
  } catch (err) {
    showFatal(app, 'The 3D view could not start (WebGL)', [String(err && err.message ? err.message : err)]);
    return;
  }
  const plots = new Plots(plotsBox, model.plots, { onSeek: (t) => seek(t), events: model.events, tRange: [t0, t1] });

  // --- time
  let t = t0;
  let playing = false;
  let last = null;

  function updateHud() {
    hudTime.textContent = `t = ${fmtT(t)}`;
    if (scene.contact === null) hudContact.style.display = 'none';
    else {
      hudContact.textContent = scene.contact ? 'contact' : 'no contact';
      hudContact.className = `hud-contact ${scene.contact ? 'on' : 'off'}`;
    }
    const f = scene.forces || {};
    const parts = [];
    if (f.ft !== undefined) parts.push(`|F/T| ${f.ft.toFixed(2)} N`);
    if (f.operator) parts.push(`operator ${f.operator.toFixed(1)} N`);
    if (f.collision) parts.push(`collision ${f.collision.toFixed(1)} N`);
    hudForce.textContent = parts.join('  ·  ');
  }

  function writeProbe() {
    if (!probeEl) return;
    const arm = (key) => model.bodies.filter((b) => b.arm === key).map((b) => ReplayScene.worldPos(scene.bodyObjects[b.index]));
    const out = {
      t,
      frame: locate(model.t, t).i,
      A_tip: scene.tips.A ? ReplayScene.worldPos(scene.tips.A) : null,
      B_tip: scene.tips.B ? ReplayScene.worldPos(scene.tips.B) : null,
      A_base: model.arms.A.base ? ReplayScene.worldPos(scene.bodyObjects[model.arms.A.base.index]) : null,
      B_base: model.arms.B.base ? ReplayScene.worldPos(scene.bodyObjects[model.arms.B.base.index]) : null,
      A_bodies: arm('A'),
      B_bodies: arm('B'),
      contact: scene.contact,
      status_ok: st.ok,
    };
    probeEl.textContent = JSON.stringify(out);
  }

  function draw() {
    const { i, a } = locate(model.t, t);
    scene.setTime(i, a);
    scene.render();
    slider.value = String(t);
    timeLabel.textContent = `${fmtT(t)} / ${fmtT(t1)}`;
    plots.setTime(t);
    updateHud();
    writeProbe();
  }

  function seek(tNew) {
    const v = Number(tNew);
    if (!Number.isFinite(v)) return;
    t = Math.min(t1, Math.max(t0, v));
    draw();
  }

  function setPlaying(p) {
    playing = p && t1 > t0;
    if (playing && t >= t1) t = t0;
    btnPlay.textContent = playing ? '❚❚' : '▶';
    btnPlay.classList.toggle('playing', playing);
    last = null;
    if (playing) requestAnimationFrame(tick);
  }

  function tick(now) {
    if (!playing) return;
    if (last !== null) {
      const dt = Math.min(0.1, (now - last) / 1000);
      t = Math.min(t1, t + dt * Number(speed.value));
      draw();
      if (t >= t1) {
        setPlaying(false);
        return;
      }
    }
    last = now;
    requestAnimationFrame(tick);
  }

  slider.addEventListener('input', () => seek(slider.value));
  btnPlay.addEventListener('click', () => setPlaying(!playing));
  btnReset.addEventListener('click', () => {
    scene.resetView();
    draw();
  });
  btnPng.addEventListener('click', () => {
    scene.render();
    const a = document.createElement('a');
    a.download = `${(data.title || 'replay').replace(/[^\w.-]+/g, '_')}_t${t.toFixed(2)}.png`;
    a.href = scene.renderer.domElement.toDataURL('image/png');
    a.click();
  });
  for (const [key, cb] of Object.entries(toggles)) {
    cb.addEventListener('change', () => {
      scene.setGroupVisible(key, cb.checked);
      draw();
    });
  }
  scene.controls.addEventListener('change', () => {
    if (!playing) scene.render();
  });
  window.addEventListener('keydown', (e) => {
    if (e.target && (e.target.tagName === 'SELECT' || (e.target.tagName === 'INPUT' && e.target.type !== 'range' && e.target.type !== 'checkbox'))) return;
    const step = () => {
      const { i } = locate(model.t, t);
      return i;
    };
    if (e.code === 'Space') {
      e.preventDefault();
      setPlaying(!playing);
    } else if (e.code === 'ArrowRight' || e.code === 'ArrowLeft') {
      e.preventDefault();
      const i = step();
      const exact = Math.abs(model.t[i] - t) < 1e-9;
      const j = e.code === 'ArrowRight' ? Math.min(model.N - 1, i + 1) : Math.max(0, exact ? i - 1 : i);
      setPlaying(false);
      seek(model.t[j]);
    } else if (e.code === 'Home') seek(t0);
    else if (e.code === 'End') seek(t1);
  });

  const onResize = () => {
    scene.resize();
    plots.resize();
    draw();
  };
  window.addEventListener('resize', onResize);
  if (typeof ResizeObserver !== 'undefined') new ResizeObserver(() => onResize()).observe(view);

  // --- public API (used by tests and by anyone scripting a video)
  window.reldynReplay = {
    seek: (tt) => {
      seek(tt);
      return t;
    },
    get time() {
      return t;
    },
    get range() {
      return [t0, t1];
    },
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    get playing() {
      return playing;
    },
    setSpeed: (s) => {
      speed.value = String(s);
    },
    project: (p) => scene.project(p),
    setArmVisible: (key, v) => {
      scene.setArmVisible(key, v);
      draw();
    },
    setOverlayVisible: (group, v) => {
      if (toggles[group]) toggles[group].checked = v;
      scene.setGroupVisible(group, v);
      draw();
    },
    background: BACKGROUND,
    scene,
    plots,
    model,
    ready: false,
  };

  // --- open: ?t= seconds (paused), ?speed=, ?play=1
  const sp = Number(params.get('speed'));
  if (SPEEDS.includes(sp)) speed.value = String(sp);
  scene.resize();
  plots.resize();
  const tq = params.get('t');
  seek(tq !== null && tq !== '' && Number.isFinite(Number(tq)) ? Number(tq) : t0);
  window.reldynReplay.ready = true;
  document.body.dataset.ready = '1';
  if (params.get('play') === '1' && tq === null) setPlaying(true);
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
