// attslam report: draws the page's plots as inline SVG from the JSON in <script id="report-data">.
// No library, no network: every plot is made here. Each plot is an <svg class="plot" id="plot-..."> with
// data-series="N" (the browser test checks them); when everything is drawn, <body data-rendered="ok">.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const COLOURS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf'];
const STAGES = [
  ['orb_ms', 'ORB', '#1f77b4'],
  ['matching_ms', 'matching', '#ff7f0e'],
  ['pose_ms', 'pose optimisation', '#2ca02c'],
  ['keyframe_ms', 'keyframe decision', '#d62728'],
  ['mapping_ms', 'mapping hand-off', '#9467bd'],
  ['saliency_ms', 'saliency', '#8c564b'],
  ['other_ms', 'other (initialisation, bookkeeping)', '#7f7f7f'],
];

const HTML_TAGS =
    new Set(['div', 'p', 'h2', 'table', 'thead', 'tbody', 'tr', 'td', 'th', 'figure', 'figcaption', 'img', 'section']);

function el(name, attrs, parent, text) {
  const e = HTML_TAGS.has(name) ? document.createElement(name) : document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}

function fmt(v, digits) {
  if (v === null || v === undefined || !isFinite(v)) return 'n/a';
  return Number(v).toFixed(digits);
}

// Ticks at 1, 2 or 5 times a power of ten, about `count` of them over [lo, hi].
function niceTicks(lo, hi, count) {
  if (!(hi > lo)) {
    hi = lo + 1;
  }
  const raw = (hi - lo) / Math.max(count, 1);
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
  const ticks = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step)
    ticks.push(Math.abs(t) < step * 1e-9 ? 0 : t);
  return {ticks, step};
}

function tickText(t, step) {
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  return t.toFixed(Math.min(digits, 6));
}

function extent(arrays, pad) {
  let lo = Infinity, hi = -Infinity;
  for (const a of arrays)
    for (const v of a)
      if (v !== null && isFinite(v)) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
  if (lo === Infinity) {
    lo = 0;
    hi = 1;
  }
  if (hi === lo) {
    hi = lo + 1;
  }
  const d = (hi - lo) * (pad || 0);
  return [lo - d, hi + d];
}

// A plot frame: axes with ticks and labels, a title and a legend. Returns {svg, x(v), y(v), g} in data units.
function frame(parent, opt) {
  const W = opt.width || 640, L = 62, R = 16, B = 46;
  // The legend: rows of items under the title, outside the plotting area, so it never hides data.
  const rows = [];
  let row = [], used = 0;
  for (const item of opt.legend || []) {
    const w = 26 + 6.2 * item.name.length;
    if (row.length && L + used + w > W - R) {
      rows.push(row);
      row = [];
      used = 0;
    }
    row.push({item, at: used});
    used += w;
  }
  if (row.length) rows.push(row);
  const T = 30 + 15 * rows.length;
  const H = (opt.height || 320) + 15 * rows.length;
  const svg =
      el('svg', {
        class: 'plot',
        id: opt.id,
        width: W,
        height: H,
        viewBox: `0 0 ${W} ${H}`,
        'data-series': String(opt.series || 0),
        role: 'img',
        'aria-label': opt.title
      },
         parent);
  const lg = el('g', {class: 'legend'}, svg);
  rows.forEach((r, i) => {
    for (const {item, at} of r) {
      const yy = 34 + 15 * i;
      el('rect', {x: L + at, y: yy - 9, width: 12, height: 10, fill: item.colour}, lg);
      el('text', {x: L + at + 16, y: yy}, lg, item.name);
    }
  });
  let [x0, x1] = opt.xr, [y0, y1] = opt.yr;
  const pw = W - L - R, ph = H - T - B;
  if (opt.equal) {  // same metres per pixel on both axes (a top view)
    const sx = pw / (x1 - x0), sy = ph / (y1 - y0), s = Math.min(sx, sy);
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    x0 = cx - pw / s / 2;
    x1 = cx + pw / s / 2;
    y0 = cy - ph / s / 2;
    y1 = cy + ph / s / 2;
  }
  const x = (v) => L + (v - x0) / (x1 - x0) * pw;
  const y = (v) => T + ph - (v - y0) / (y1 - y0) * ph;
  el('text', {x: L, y: 17, class: 'title'}, svg, opt.title);
  const axis = el('g', {class: 'axis'}, svg);
  const xt = niceTicks(x0, x1, Math.max(3, Math.floor(pw / 80)));
  for (const t of xt.ticks) {
    el('line', {x1: x(t), x2: x(t), y1: T, y2: T + ph, class: 'gridline'}, axis);
    el('text', {x: x(t), y: T + ph + 14, 'text-anchor': 'middle'}, axis, tickText(t, xt.step));
  }
  const yt = niceTicks(y0, y1, Math.max(3, Math.floor(ph / 45)));
  for (const t of yt.ticks) {
    el('line', {x1: L, x2: L + pw, y1: y(t), y2: y(t), class: 'gridline'}, axis);
    el('text', {x: L - 5, y: y(t) + 4, 'text-anchor': 'end'}, axis, tickText(t, yt.step));
  }
  el('rect', {x: L, y: T, width: pw, height: ph, fill: 'none', stroke: '#444'}, axis);
  el('text', {x: L + pw / 2, y: H - 8, 'text-anchor': 'middle'}, axis, opt.xlabel);
  el('text', {x: 14, y: T + ph / 2, 'text-anchor': 'middle', transform: `rotate(-90 14 ${T + ph / 2})`}, axis,
     opt.ylabel);
  const clipId = opt.id + '-clip';
  const defs = el('defs', {}, svg);
  const clip = el('clipPath', {id: clipId}, defs);
  el('rect', {x: L, y: T, width: pw, height: ph}, clip);
  const g = el('g', {'clip-path': `url(#${clipId})`}, svg);
  return {svg, g, x, y, L, T, pw, ph};
}

function polyline(f, xs, ys, colour, width, dash) {
  let d = '', pen = false;
  for (let i = 0; i < xs.length; ++i) {
    if (xs[i] === null || ys[i] === null || !isFinite(ys[i])) {
      pen = false;
      continue;
    }
    d += (pen ? 'L' : 'M') + f.x(xs[i]).toFixed(1) + ' ' + f.y(ys[i]).toFixed(1);
    pen = true;
  }
  const attrs = {d, fill: 'none', stroke: colour, 'stroke-width': width || 1.4};
  if (dash) attrs['stroke-dasharray'] = dash;
  return el('path', attrs, f.g);
}

function quantile(sorted, q) {
  if (!sorted.length) return null;
  const pos = q * (sorted.length - 1), lo = Math.floor(pos), hi = Math.ceil(pos);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo);
}

function section(root, title, note) {
  const s = el('section', {}, root);
  el('h2', {}, s, title);
  if (note) el('p', {class: 'note'}, s, note);
  return el('div', {class: 'grid'}, s);
}

function summaryTable(root, data) {
  const grid = section(
      root, data.runs.length > 1 ? 'Runs side by side' : 'Run',
      'Mean tracking time is the Attention-SLAM paper\'s: total tracking time / frames, every frame included. ' +
          'P_i = (T_ref - T) / T_ref against the first run. gamma = log(beta_ref / beta): the paper\'s formula says ' +
          'log2, its table\'s numbers are log10; both are given. ATE: RMSE after Sim(3) alignment, camera positions.');
  const t = el('table', {id: 'table-compare'}, grid);
  const head = [
    'run', 'frames', 'mean tracking ms', 'median ms', 'p99 ms', 'max ms', 'P_i', 'ATE RMSE m', 'keyframes',
    'tracked after init', 'beta', 'gamma log10', 'gamma log2'
  ];
  const hr = el('tr', {}, el('thead', {}, t));
  for (const h of head) el('th', {}, hr, h);
  const body = el('tbody', {}, t);
  for (const r of data.comparison) {
    const tr = el('tr', {}, body);
    const cells = [
      r.label, String(r.frames), fmt(r.mean_ms, 2), fmt(r.median_ms, 2), fmt(r.p99_ms, 2), fmt(r.max_ms, 2),
      r.p_i === null ? 'n/a' : fmt(100 * r.p_i, 1) + ' %', fmt(r.ate_rmse_m, 4), String(r.keyframes),
      r.tracked_ratio === null ? 'n/a' : fmt(100 * r.tracked_ratio, 1) + ' %', fmt(r.beta, 3), fmt(r.gamma_log10, 4),
      fmt(r.gamma_log2, 4)
    ];
    for (const c of cells) el('td', {}, tr, c);
  }
}

function trajectoryPlot(grid, runs) {
  const withGt = runs.filter((r) => r.ate.t_s.length > 0);
  if (!withGt.length) {
    el('p', {class: 'note'}, grid, 'No ground truth: no trajectory or ATE plot.');
    return;
  }
  const xs = [], ys = [];
  for (const r of withGt) {
    xs.push(r.ate.gt_x, r.ate.est_x);
    ys.push(r.ate.gt_y, r.ate.est_y);
  }
  const legend = [{name: 'ground truth', colour: '#000'}].concat(
      withGt.map((r, i) => ({name: r.label, colour: COLOURS[i % COLOURS.length]})));
  const f = frame(grid, {
    id: 'plot-trajectory',
    title: 'Trajectory, top view (estimate Sim(3)-aligned)',
    xlabel: 'x (m)',
    ylabel: 'y (m)',
    xr: extent(xs, 0.05),
    yr: extent(ys, 0.05),
    equal: true,
    width: 560,
    height: 460,
    series: 1 + withGt.length,
    legend
  });
  polyline(f, withGt[0].ate.gt_x, withGt[0].ate.gt_y, '#000', 1.6, '5 3');
  withGt.forEach((r, i) => polyline(f, r.ate.est_x, r.ate.est_y, COLOURS[i % COLOURS.length], 1.3));
}

function atePlot(grid, runs) {
  const withGt = runs.filter((r) => r.ate.t_s.length > 0);
  if (!withGt.length) return;
  const f = frame(grid, {
    id: 'plot-ate',
    title: 'ATE over time (position error after alignment)',
    xlabel: 'time since the first frame (s)',
    ylabel: 'error (m)',
    xr: extent(withGt.map((r) => r.ate.t_s)),
    yr: [0, extent(withGt.map((r) => r.ate.error_m))[1] * 1.05],
    width: 640,
    height: 300,
    series: withGt.length,
    legend: withGt.map((r, i) => ({name: r.label, colour: COLOURS[i % COLOURS.length]}))
  });
  withGt.forEach((r, i) => polyline(f, r.ate.t_s, r.ate.error_m, COLOURS[i % COLOURS.length], 1.2));
}

// Per frame: each stage's time, and "other" = total minus the stages. Long runs are shown as at most `bins`
// columns, each the frame with the largest total of its bin, so that no spike disappears.
function stagePlot(grid, run, k) {
  const fr = run.frames, n = fr.total_ms.length;
  if (!n) return;
  const bins = Math.min(n, 1600), per = n / bins;
  const pick = [];
  for (let b = 0; b < bins; ++b) {
    let best = Math.floor(b * per);
    for (let i = Math.floor(b * per); i < Math.floor((b + 1) * per); ++i)
      if (fr.total_ms[i] > fr.total_ms[best]) best = i;
    pick.push(best);
  }
  const value = (key, i) => {
    if (key !== 'other_ms') return fr[key][i] || 0;
    let s = 0;
    for (const [kk] of STAGES)
      if (kk !== 'other_ms') s += fr[kk][i] || 0;
    return Math.max(0, (fr.total_ms[i] || 0) - s);
  };
  const ts = pick.map((i) => fr.t_s[i]);
  const top = Math.max(...pick.map((i) => fr.total_ms[i] || 0)) * 1.05 || 1;
  const f = frame(grid, {
    id: `plot-stages-${k}`,
    title: `Tracking time per stage, stacked: ${run.label}`,
    xlabel: 'time since the first frame (s)',
    ylabel: 'tracking time (ms)',
    xr: extent([ts]),
    yr: [0, top],
    width: 900,
    height: 320,
    series: STAGES.length,
    legend: STAGES.map(([, name, colour]) => ({name, colour}))
  });
  const base = new Array(pick.length).fill(0);
  for (const [key, , colour] of STAGES) {
    const upper = pick.map((i, j) => base[j] + value(key, i));
    let d = '';
    for (let j = 0; j < pick.length; ++j) d += (j ? 'L' : 'M') + f.x(ts[j]).toFixed(1) + ' ' + f.y(upper[j]).toFixed(1);
    for (let j = pick.length - 1; j >= 0; --j) d += 'L' + f.x(ts[j]).toFixed(1) + ' ' + f.y(base[j]).toFixed(1);
    el('path', {d: d + 'Z', fill: colour, 'fill-opacity': 0.85, stroke: 'none'}, f.g);
    for (let j = 0; j < pick.length; ++j) base[j] = upper[j];
  }
  if (n > bins) {
    el('p', {class: 'note'}, grid, `${n} frames in ${bins} columns; each column is the slowest frame of its bin.`);
  }
}

function percentileMarks(f, sorted, colour, k) {
  const marks = [['p50', 0.5], ['p90', 0.9], ['p99', 0.99], ['max', 1]];
  marks.forEach(([name, q], i) => {
    const v = quantile(sorted, q);
    el('line', {x1: f.x(v), x2: f.x(v), y1: f.T, y2: f.T + f.ph, stroke: colour, 'stroke-dasharray': '3 3'}, f.g);
    el('text', {x: f.x(v) + 3, y: f.T + f.ph - 8 - 13 * (k * 4 + i), fill: colour}, f.g, `${name} ${v.toFixed(2)} ms`);
  });
}

function latencyDistribution(grid, runs) {
  const sorted = runs.map((r) => r.frames.total_ms.filter((v) => v !== null).slice().sort((a, b) => a - b));
  const hi = Math.max(...sorted.map((s) => s[s.length - 1] || 0)) * 1.02 || 1;
  const nb = 60, w = hi / nb;
  const hists = sorted.map((s) => {
    const h = new Array(nb).fill(0);
    for (const v of s) h[Math.min(nb - 1, Math.floor(v / w))] += 1;
    return h.map((c) => 100 * c / Math.max(1, s.length));
  });
  const ymax = Math.max(...hists.map((h) => Math.max(...h))) * 1.1 || 1;
  const legend = runs.map((r, i) => ({name: r.label, colour: COLOURS[i % COLOURS.length]}));
  const fh = frame(grid, {
    id: 'plot-histogram',
    title: 'Tracking time per frame: histogram (every frame)',
    xlabel: 'tracking time (ms)',
    ylabel: 'frames (%)',
    xr: [0, hi],
    yr: [0, ymax],
    width: 640,
    height: 300,
    series: runs.length,
    legend
  });
  hists.forEach((h, k) => {
    const bw = (fh.x(w) - fh.x(0)) / runs.length;
    h.forEach((c, b) => {
      if (c <= 0) return;
      el('rect', {
        x: fh.x(b * w) + k * bw,
        y: fh.y(c),
        width: Math.max(bw - 0.5, 0.5),
        height: fh.y(0) - fh.y(c),
        fill: COLOURS[k % COLOURS.length],
        'fill-opacity': 0.8
      },
         fh.g);
    });
  });
  const fc = frame(grid, {
    id: 'plot-cdf',
    title: 'Tracking time per frame: CDF, p50 / p90 / p99 / max marked',
    xlabel: 'tracking time (ms)',
    ylabel: 'fraction of frames at or below',
    xr: [0, hi],
    yr: [0, 1],
    width: 640,
    height: 300,
    series: runs.length,
    legend
  });
  sorted.forEach((s, k) => {
    const colour = COLOURS[k % COLOURS.length];
    let d = '';
    s.forEach((v, i) => {
      d += (i ? 'L' : 'M') + fc.x(v).toFixed(1) + ' ' + fc.y((i + 1) / s.length).toFixed(1);
    });
    el('path', {d, fill: 'none', stroke: colour, 'stroke-width': 1.5}, fc.g);
    percentileMarks(fc, s, colour, k);
  });
}

function timelinePlot(grid, runs) {
  const legend = runs.map((r, i) => ({name: r.label, colour: COLOURS[i % COLOURS.length]}));
  const xr = extent(runs.map((r) => r.frames.t_s));
  const kf = frame(grid, {
    id: 'plot-keyframes',
    title: 'Keyframes in the map (ticks: keyframes made)',
    xlabel: 'time since the first frame (s)',
    ylabel: 'keyframes',
    xr,
    yr: [0, extent(runs.map((r) => r.frames.map_keyframes))[1] * 1.1],
    width: 640,
    height: 280,
    series: runs.length,
    legend
  });
  runs.forEach((r, i) => {
    const colour = COLOURS[i % COLOURS.length];
    polyline(kf, r.frames.t_s, r.frames.map_keyframes, colour, 1.4);
    r.frames.keyframe.forEach((v, j) => {
      if (v)
        el('line', {
          x1: kf.x(r.frames.t_s[j]),
          x2: kf.x(r.frames.t_s[j]),
          y1: kf.T + kf.ph - 2 - 6 * i,
          y2: kf.T + kf.ph - 7 - 6 * i,
          stroke: colour
        },
           kf.g);
    });
  });
  const mp = frame(grid, {
    id: 'plot-map-points',
    title: 'Map points',
    xlabel: 'time since the first frame (s)',
    ylabel: 'map points',
    xr,
    yr: [0, extent(runs.map((r) => r.frames.map_points))[1] * 1.1],
    width: 640,
    height: 280,
    series: runs.length,
    legend
  });
  runs.forEach((r, i) => polyline(mp, r.frames.t_s, r.frames.map_points, COLOURS[i % COLOURS.length], 1.4));
}

function realtimePlot(root, runs) {
  const rt = runs.filter((r) => r.stats.realtime);
  const grid = section(
      root, 'Realtime replay',
      rt.length ?
          'End-to-end latency: from the frame\'s arrival (its timestamp, scaled by --rate) to its pose. ' +
              'Red ticks: frames dropped before this one (drop policy).' :
          'No run here was a realtime replay (attslam run --realtime): frames were fed as fast as tracking went.');
  rt.forEach((r, k) => {
    const s = r.stats.realtime;
    el('p', {class: 'note'}, grid,
       `${r.label}: ${s.dropped} of ${r.stats.frames + s.dropped} frames dropped; ` +
           `latency p50 ${fmt(s.latency_ms.median, 2)} ms, p99 ${fmt(s.latency_ms.p99, 2)} ms, max ${
               fmt(s.latency_ms.max, 2)} ms.`);
    const f = frame(grid, {
      id: `plot-realtime-${k}`,
      title: `End-to-end latency: ${r.label}`,
      xlabel: 'time since the first frame (s)',
      ylabel: 'latency (ms)',
      xr: extent([r.frames.t_s]),
      yr: [0, extent([r.frames.latency_ms])[1] * 1.1],
      width: 900,
      height: 280,
      series: 2,
      legend:
          [{name: 'latency', colour: COLOURS[k % COLOURS.length]}, {name: 'frames dropped before', colour: '#d62728'}]
    });
    polyline(f, r.frames.t_s, r.frames.latency_ms, COLOURS[k % COLOURS.length], 1.1);
    r.frames.dropped_before.forEach((v, j) => {
      if (v > 0)
        el('line', {
          x1: f.x(r.frames.t_s[j]),
          x2: f.x(r.frames.t_s[j]),
          y1: f.T + f.ph,
          y2: f.T + f.ph - 4 - 3 * v,
          stroke: '#d62728'
        },
           f.g);
    });
  });
}

function overlaysSection(root, runs) {
  const with_ = runs.filter((r) => r.overlays.length);
  const grid = section(
      root, 'Saliency of a few keyframes',
      with_.length ? 'Each keyframe with its own frame\'s saliency map blended over it (JET: blue low, red high); ' +
              'its keypoints are weighted w = (p + b) / 255 in every optimisation.' :
                     'No run here had saliency on (--saliency none weights every observation 1).');
  with_.forEach((r, k) => {
    const box = el('div', {class: 'overlays', id: `saliency-overlays-${k}`}, grid);
    el('p', {class: 'note'}, box, r.label);
    for (const o of r.overlays) {
      const fig = el('figure', {}, box);
      el('img', {src: o.src, alt: `saliency overlay of frame ${o.frame}`}, fig);
      el('figcaption', {}, fig, `frame ${o.frame}`);
    }
  });
}

function main() {
  const data = JSON.parse(document.getElementById('report-data').textContent);
  const root = document.getElementById('report');
  summaryTable(root, data);
  const traj = section(root, 'Trajectory and accuracy');
  trajectoryPlot(traj, data.runs);
  atePlot(traj, data.runs);
  const stages = section(
      root, 'Tracking time per frame, by stage',
      'Every frame of the run, initialisation included, on the tracking thread.');
  data.runs.forEach((r, k) => stagePlot(stages, r, k));
  latencyDistribution(section(root, 'Tracking-time distribution'), data.runs);
  timelinePlot(section(root, 'Map over time'), data.runs);
  realtimePlot(root, data.runs);
  overlaysSection(root, data.runs);
  document.body.setAttribute('data-rendered', 'ok');
}

main();
