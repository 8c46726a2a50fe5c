// Validation of window.RELDYN_REPLAY (format version 1, docs/replay.md) and time look-up.
// Every structural problem is collected into `errors` (the page refuses to draw) or `warnings`
// (drawn anyway; the problem is printed with console.warn).

export const FORMAT_VERSION = 1;

const GEOM_TYPES = new Set(['plane', 'sphere', 'capsule', 'ellipsoid', 'cylinder', 'box']);

function isNum(x) {
  return typeof x === 'number' && Number.isFinite(x);
}

function isNumArray(a, n) {
  if (!Array.isArray(a) || (n !== undefined && a.length !== n)) return false;
  for (let i = 0; i < a.length; i++) if (!isNum(a[i])) return false;
  return true;
}

// Numeric arrays may be long: check only lengths and a sample of the values, and every value
// for non-finite numbers (JSON cannot hold NaN, but a writer could emit `null`).
function checkFlat(name, a, len, errors) {
  if (!Array.isArray(a)) {
    errors.push(`${name} is not an array`);
    return false;
  }
  if (a.length !== len) {
    errors.push(`${name} has ${a.length} numbers, expected ${len}`);
    return false;
  }
  for (let i = 0; i < a.length; i++) {
    if (!isNum(a[i])) {
      errors.push(`${name}[${i}] is not a finite number (${JSON.stringify(a[i])})`);
      return false;
    }
  }
  return true;
}

/**
 * Checks the replay object and returns a normalised model:
 * {errors, warnings, data, bodies (with .moving index), movingCount, N, t, arms: {A, B}}
 */
export function validate(raw) {
  const errors = [];
  const warnings = [];
  const out = { errors, warnings };
  if (raw === undefined || raw === null) {
    errors.push('no replay data: replay_data.js is missing beside replay.html or did not set window.RELDYN_REPLAY');
    return out;
  }
  if (typeof raw !== 'object') {
    errors.push('window.RELDYN_REPLAY is not an object');
    return out;
  }
  if (raw.version !== FORMAT_VERSION) {
    errors.push(`unsupported replay format version ${JSON.stringify(raw.version)} (this viewer reads version ${FORMAT_VERSION})`);
    return out;
  }
  out.data = raw;

  // frames
  const fr = raw.frames;
  if (!fr || !Array.isArray(fr.t) || fr.t.length < 1) {
    errors.push('frames.t must be a non-empty array of times (s)');
    return out;
  }
  const t = fr.t;
  const N = t.length;
  for (let i = 0; i < N; i++) {
    if (!isNum(t[i])) {
      errors.push(`frames.t[${i}] is not a finite number`);
      return out;
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      errors.push(`frames.t must increase strictly (frames.t[${i}] = ${t[i]} after ${t[i - 1]})`);
      return out;
    }
  }
  out.N = N;
  out.t = t;

  // bodies
  if (!Array.isArray(raw.bodies) || raw.bodies.length === 0) {
    errors.push('bodies must be a non-empty array');
    return out;
  }
  const byName = new Map();
  let moving = 0;
  out.bodies = raw.bodies.map((b, bi) => {
    const nb = { index: bi, name: String(b && b.name !== undefined ? b.name : `body ${bi}`), arm: null, geoms: [], pose: null, moving: -1 };
    if (!b || typeof b !== 'object') {
      errors.push(`bodies[${bi}] is not an object`);
      return nb;
    }
    if (b.arm !== undefined && b.arm !== null) {
      if (b.arm === 'A' || b.arm === 'B') nb.arm = b.arm;
      else errors.push(`bodies[${bi}].arm must be "A", "B" or null, not ${JSON.stringify(b.arm)}`);
    }
    if (b.pose !== undefined && b.pose !== null) {
      if (isNumArray(b.pose, 7)) nb.pose = b.pose;
      else errors.push(`bodies[${bi}].pose must be 7 numbers [x, y, z, qw, qx, qy, qz]`);
    } else {
      nb.moving = moving++;
    }
    const geoms = b.geoms === undefined ? [] : b.geoms;
    if (!Array.isArray(geoms)) errors.push(`bodies[${bi}].geoms must be an array`);
    else {
      geoms.forEach((g, gi) => {
        const where = `bodies[${bi}] (${nb.name}).geoms[${gi}]`;
        if (!g || typeof g !== 'object') {
          errors.push(`${where} is not an object`);
          return;
        }
        if (!GEOM_TYPES.has(g.type)) {
          warnings.push(`${where}: geom type ${JSON.stringify(g.type)} is not drawn (known: ${[...GEOM_TYPES].join(', ')})`);
          return;
        }
        const ng = {
          type: g.type,
          size: g.size === undefined ? [0, 0, 0] : g.size,
          pos: g.pos === undefined ? [0, 0, 0] : g.pos,
          quat: g.quat === undefined ? [1, 0, 0, 0] : g.quat,
          rgba: g.rgba === undefined ? [0.6, 0.6, 0.6, 1] : g.rgba,
          role: g.role === undefined ? null : g.role,
        };
        if (!isNumArray(ng.size, 3)) errors.push(`${where}.size must be 3 numbers`);
        if (!isNumArray(ng.pos, 3)) errors.push(`${where}.pos must be 3 numbers`);
        if (!isNumArray(ng.quat, 4)) errors.push(`${where}.quat must be 4 numbers [w, x, y, z]`);
        if (!isNumArray(ng.rgba, 4)) errors.push(`${where}.rgba must be 4 numbers in [0, 1]`);
        if (ng.role !== null && ng.role !== 'tool' && ng.role !== 'own_color') {
          warnings.push(`${where}: unknown role ${JSON.stringify(ng.role)} (known: tool, own_color)`);
        }
        nb.geoms.push(ng);
      });
    }
    if (byName.has(nb.name)) warnings.push(`body name ${JSON.stringify(nb.name)} is used twice`);
    else byName.set(nb.name, nb);
    return nb;
  });
  out.movingCount = moving;
  checkFlat('frames.poses', fr.poses === undefined ? [] : fr.poses, N * moving * 7, errors);

  const bodyRef = (ref, where) => {
    if (typeof ref === 'number' && Number.isInteger(ref) && ref >= 0 && ref < out.bodies.length) return out.bodies[ref];
    if (typeof ref === 'string' && byName.has(ref)) return byName.get(ref);
    errors.push(`${where} does not name a body (an index into bodies or a body's name): ${JSON.stringify(ref)}`);
    return null;
  };

  // arms
  out.arms = {};
  const arms = raw.arms || {};
  for (const key of ['A', 'B']) {
    const a = arms[key];
    if (!a || typeof a !== 'object') {
      errors.push(`arms.${key} is missing`);
      continue;
    }
    const na = {
      key,
      label: a.label === undefined ? `arm ${key}` : String(a.label),
      color: a.color === undefined ? (key === 'A' ? '#6f86a6' : '#e8833a') : a.color,
      base: null,
      tip: null,
    };
    if (!a.tip || typeof a.tip !== 'object') errors.push(`arms.${key}.tip is missing ({body, pos, quat})`);
    else {
      const body = bodyRef(a.tip.body, `arms.${key}.tip.body`);
      const pos = a.tip.pos === undefined ? [0, 0, 0] : a.tip.pos;
      const quat = a.tip.quat === undefined ? [1, 0, 0, 0] : a.tip.quat;
      if (!isNumArray(pos, 3)) errors.push(`arms.${key}.tip.pos must be 3 numbers`);
      if (!isNumArray(quat, 4)) errors.push(`arms.${key}.tip.quat must be 4 numbers [w, x, y, z]`);
      if (body) na.tip = { body, pos, quat };
    }
    if (a.base_body !== undefined) na.base = bodyRef(a.base_body, `arms.${key}.base_body`);
    else {
      na.base = out.bodies.find((b) => b.arm === key) || (na.tip ? na.tip.body : null);
    }
    out.arms[key] = na;
  }

  // overlays (all optional)
  const ov = raw.overlays || {};
  out.overlays = {};
  const optFlat = (name, stride) => {
    const a = ov[name];
    if (a === undefined || a === null) return null;
    return checkFlat(`overlays.${name}`, a, N * stride, errors) ? a : null;
  };
  out.overlays.frame3_desired_rel = optFlat('frame3_desired_rel', 7);
  out.overlays.ft = optFlat('ft', 6);
  out.overlays.operator = optFlat('operator', 6);
  out.overlays.collision = optFlat('collision', 6);
  out.overlays.contact = optFlat('contact', 1);
  out.overlays.force_scale = isNum(ov.force_scale) && ov.force_scale > 0 ? ov.force_scale : 0.01;
  for (const k of Object.keys(ov)) {
    if (!['frame3_desired_rel', 'ft', 'operator', 'collision', 'contact', 'force_scale'].includes(k)) {
      warnings.push(`overlays.${k} is not a known overlay and is not drawn`);
    }
  }

  // plots (optional)
  out.plots = null;
  if (raw.plots !== undefined && raw.plots !== null) {
    const p = raw.plots;
    if (!Array.isArray(p.t) || !Array.isArray(p.panels)) errors.push('plots must be {t: [M], panels: [...]}');
    else {
      const M = p.t.length;
      p.panels.forEach((panel, pi) => {
        if (!panel || !Array.isArray(panel.series)) {
          errors.push(`plots.panels[${pi}].series must be an array`);
          return;
        }
        panel.series.forEach((s, si) => {
          if (!s || !Array.isArray(s.y) || s.y.length !== M) {
            errors.push(`plots.panels[${pi}].series[${si}].y must have ${M} values (one per plots.t)`);
          }
        });
      });
      out.plots = p;
    }
  }

  // status: a run is shown as good only if status.ok is exactly true
  const st = raw.status || {};
  out.status = {
    ok: st.ok === true,
    known: st.ok === true || st.ok === false,
    text: typeof st.text === 'string' ? st.text : '',
    t_fail: isNum(st.t_fail) ? st.t_fail : null,
  };
  if (!out.status.known) warnings.push('status.ok is missing: the run is shown as of unknown outcome');

  out.events = [];
  if (Array.isArray(raw.events)) {
    raw.events.forEach((e, ei) => {
      if (e && isNum(e.t)) out.events.push({ t: e.t, text: String(e.text || ''), level: e.level === 'error' || e.level === 'warn' ? e.level : 'info' });
      else warnings.push(`events[${ei}] has no numeric t`);
    });
  }
  if (out.status.t_fail !== null && !out.events.some((e) => e.level === 'error' && Math.abs(e.t - out.status.t_fail) < 1e-9)) {
    out.events.push({ t: out.status.t_fail, text: out.status.text || 'failed', level: 'error' });
  }
  return out;
}

/**
 * Index i and weight a (0 <= a < 1) such that time t lies between frames i and i + 1:
 * value(t) = (1 - a) v[i] + a v[i + 1]. t is clamped to [t[0], t[N-1]].
 */
export function locate(times, t) {
  const N = times.length;
  if (N === 1 || !(t > times[0])) return { i: 0, a: 0 };
  if (t >= times[N - 1]) return { i: N - 1, a: 0 };
  let lo = 0;
  let hi = N - 1; // times[lo] <= t < times[hi]
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  return { i: lo, a: (t - times[lo]) / (times[hi] - times[lo]) };
}
