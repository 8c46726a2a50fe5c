// Plot panels below the 3D view (uPlot): a time cursor that follows the replay, click to seek,
// drag to zoom (x, shared by all panels), double-click to zoom out.

import uPlot from 'uplot';

const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#17becf', '#7f7f7f'];
const EVENT_COLORS = { error: '#d62728', warn: '#e6a100', info: '#7f7f7f' };

function fmt(v, digits = 4) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '–';
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e5 || a < 1e-3)) return v.toExponential(2);
  return Number(v.toPrecision(digits)).toString();
}

export class Plots {
  constructor(container, plots, { onSeek, events = [], tRange }) {
    this.container = container;
    this.panels = [];
    this.onSeek = onSeek;
    this.events = events;
    this._syncing = false;
    if (!plots || !plots.panels || plots.panels.length === 0) {
      container.classList.add('empty');
      return;
    }
    const t = plots.t;
    this.t = t;
    this.tRange = tRange;
    plots.panels.forEach((panel, pi) => {
      const box = document.createElement('div');
      box.className = 'panel';
      const title = document.createElement('div');
      title.className = 'panel-title';
      title.textContent = panel.title || `panel ${pi + 1}`;
      if (panel.unit) {
        const u = document.createElement('span');
        u.className = 'unit';
        u.textContent = ` (${panel.unit})`;
        title.appendChild(u);
      }
      box.appendChild(title);
      const host = document.createElement('div');
      host.className = 'plot-host';
      box.appendChild(host);
      container.appendChild(box);
      const series = [
        { label: 't', value: (u, v) => (v === null || v === undefined ? '–' : `${v.toFixed(3)} s`) },
        ...panel.series.map((s, si) => ({
          label: s.label || `series ${si + 1}`,
          stroke: s.color || PALETTE[si % PALETTE.length],
          width: 1.25,
          dash: s.dash ? [6, 4] : undefined,
          spanGaps: false,
          value: (u, v) => fmt(v),
          points: { show: false },
        })),
      ];
      const opts = {
        width: 400,
        height: 160,
        pxAlign: 0,
        scales: { x: { time: false } },
        series,
        legend: { show: true, live: true },
        cursor: { sync: { key: 'reldyn-replay' }, drag: { x: true, y: false, setScale: true }, points: { show: false } },
        axes: [
          { size: 28, values: (u, vals) => vals.map((v) => fmt(v, 3)), gap: 3 },
          { size: 52, values: (u, vals) => vals.map((v) => fmt(v, 3)), gap: 3 },
        ],
        hooks: {
          draw: [(u) => this._drawEvents(u)],
          setScale: [(u, key) => this._syncScale(u, key)],
        },
      };
      const data = [t, ...panel.series.map((s) => s.y)];
      const u = new uPlot(opts, data, host);
      const cursor = document.createElement('div');
      cursor.className = 'time-cursor';
      u.over.appendChild(cursor);
      // click (not a drag) seeks
      let down = null;
      u.over.addEventListener('mousedown', (e) => {
        down = [e.clientX, e.clientY];
      });
      u.over.addEventListener('mouseenter', () => {
        this._hover = true;
      });
      u.over.addEventListener('mouseleave', () => {
        this._hover = false;
        setTimeout(() => this.setTime(this._t), 0);
      });
      u.over.addEventListener('click', (e) => {
        if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 3) return;
        const rect = u.over.getBoundingClientRect();
        const tv = u.posToVal(e.clientX - rect.left, 'x');
        if (Number.isFinite(tv)) this.onSeek(tv);
      });
      this.panels.push({ u, cursor, host });
    });
    this.resize();
  }

  _drawEvents(u) {
    if (!this.events.length) return;
    const ctx = u.ctx;
    ctx.save();
    ctx.lineWidth = Math.max(1, devicePixelRatio || 1);
    for (const e of this.events) {
      const x = Math.round(u.valToPos(e.t, 'x', true));
      if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
      ctx.strokeStyle = EVENT_COLORS[e.level] || EVENT_COLORS.info;
      ctx.setLineDash(e.level === 'error' ? [] : [4, 3]);
      ctx.beginPath();
      ctx.moveTo(x, u.bbox.top);
      ctx.lineTo(x, u.bbox.top + u.bbox.height);
      ctx.stroke();
    }
    ctx.restore();
  }

  _syncScale(u, key) {
    if (key !== 'x' || this._syncing) return;
    this._syncing = true;
    const { min, max } = u.scales.x;
    for (const p of this.panels) if (p.u !== u) p.u.setScale('x', { min, max });
    this._syncing = false;
    this.setTime(this._t);
  }

  resize() {
    for (const p of this.panels) {
      const w = Math.max(200, p.host.clientWidth);
      const legend = p.u.root.querySelector('.u-legend');
      const lh = legend ? legend.offsetHeight : 0;
      const h = Math.max(90, p.host.clientHeight - lh - 4);
      p.u.setSize({ width: w, height: h });
    }
    this.setTime(this._t);
  }

  // index of the plot sample nearest to time t
  nearest(t) {
    const a = this.t;
    let lo = 0;
    let hi = a.length - 1;
    if (hi < 0) return -1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (a[mid] <= t) lo = mid;
      else hi = mid;
    }
    return Math.abs(a[hi] - t) < Math.abs(a[lo] - t) ? hi : lo;
  }

  setTime(t) {
    this._t = t;
    if (t === undefined || !this.panels.length) return;
    // the legends show the values at the replay's time unless the mouse is over a plot
    const idx = this._hover ? -1 : this.nearest(t);
    for (const p of this.panels) {
      if (idx >= 0) p.u.setLegend({ idx });
      const x = p.u.valToPos(t, 'x');
      const w = p.u.over.clientWidth;
      if (!Number.isFinite(x) || x < 0 || x > w) p.cursor.style.display = 'none';
      else {
        p.cursor.style.display = '';
        p.cursor.style.transform = `translateX(${x}px)`;
      }
    }
  }
}
