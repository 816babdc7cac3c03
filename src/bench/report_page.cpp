// The HTML page of the report: a static page that loads plotly.js (copied next
// to it) and the report data (data.js), then draws every plot with Plotly.
#include "report_page.hpp"

namespace hylivo::bench::detail {

const char* const kPageHead = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@TITLE@</title>
<style>
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: right; }
th:first-child, td:first-child { text-align: left; }
.hy-plot { width: 100%; max-width: 1100px; }
.note { color: #666; font-size: 90%; }
</style>
<script src="plotly.js"></script>
<script src="data.js"></script>
</head>
<body>
<h1>@TITLE@</h1>
<div id="content"></div>
<div id="hy-status" data-total="0" data-rendered="0"></div>
<script>
)HTML";

const char* const kPageScript = R"JS(
(function () {
  'use strict';
  const D = window.HYLIVO_REPORT;
  const root = document.getElementById('content');
  const palette = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f'];
  const color = (cfg) => palette[Math.max(0, D.configurations.indexOf(cfg)) % palette.length];
  const plots = [];
  const el = (tag, text) => { const e = document.createElement(tag); if (text !== undefined) e.textContent = text; root.appendChild(e); return e; };
  const fmt = (v, d) => (v === null || v === undefined) ? '' : Number(v).toFixed(d);
  // As format_metres in the tables: three significant digits, at least three decimals.
  const metres = (v) => (v === null || v === undefined) ? '' :
      fmt(v, v === 0 ? 3 : Math.min(9, Math.max(3, 2 - Math.floor(Math.log10(Math.abs(v))))));

  function plot(title, traces, layout, map) {
    const div = el('div');
    div.id = 'plot' + plots.length;
    div.className = 'hy-plot';
    div.setAttribute('data-hy-plot', String(plots.length));
    plots.push({ div: div, traces: traces, map: map, layout: Object.assign({
      title: { text: title }, height: 380, margin: { t: 40, l: 60, r: 20, b: 50 }, legend: { orientation: 'h' } }, layout || {}) });
  }

  // One 3-D view per sequence (one WebGL context each: browsers allow about 16):
  // each run's map (coloured, subsampled) and trajectory, toggled in the legend,
  // the first run shown; the ground truth.
  function mapView(runs) {
    runs.filter((r) => r.map && r.map.error).forEach((r) => el('p', r.configuration + ': map not shown (' + r.map.error + ')').className = 'note');
    const withMap = runs.filter((r) => r.map && r.map.x);
    if (withMap.length === 0) return;
    const hex = (v) => '#' + ('00000' + v.toString(16)).slice(-6);
    const traces = [];
    withMap.forEach((r, i) => {
      const m = r.map;
      const visible = i === 0 ? true : 'legendonly';
      const marker = { size: 1.5 };
      if (m.colour === 'rgb') marker.color = m.c.map(hex);
      else if (m.colour === 'intensity') Object.assign(marker, { color: m.c, colorscale: 'Greys', reversescale: true });
      else marker.color = '#777';
      traces.push({ type: 'scatter3d', mode: 'markers', name: r.configuration + ' map (' + m.shown + ' of ' + m.points + ' points)',
        legendgroup: r.configuration, x: m.x, y: m.y, z: m.z, marker: marker, visible: visible, hoverinfo: 'skip' });
      if (m.est) traces.push({ type: 'scatter3d', mode: 'lines', name: r.configuration + ' trajectory', legendgroup: r.configuration,
        x: m.est.x, y: m.est.y, z: m.est.z, line: { color: color(r.configuration), width: 4 }, visible: visible });
    });
    const g = withMap.find((r) => r.map.gt);
    if (g) traces.push({ type: 'scatter3d', mode: 'lines', name: 'ground truth', x: g.map.gt.x, y: g.map.gt.y, z: g.map.gt.z,
      line: { color: '#000', width: 3, dash: 'dot' } });
    plot('Map (3-D; drag to rotate) with the trajectory' + (g ? ' (aligned) and the ground truth' : ''), traces,
      { height: 640, scene: { aspectmode: 'data', xaxis: { title: { text: 'x (m)' } }, yaxis: { title: { text: 'y (m)' } },
        zaxis: { title: { text: 'z (m)' } } } }, { shown: withMap[0].map.shown });
  }

  function accuracyTable() {
    el('h2', 'Accuracy: APE translation RMSE / max (m)');
    const table = el('table');
    const head = table.insertRow();
    ['Sequence'].concat(D.configurations).forEach((c) => { const th = document.createElement('th'); th.textContent = c; head.appendChild(th); });
    D.sequences.forEach((seq) => {
      const rows = D.accuracy.filter((a) => a.sequence === seq);
      const ok = rows.filter((a) => a.ape_translation_m);
      const bestR = Math.min.apply(null, ok.map((a) => a.ape_translation_m.rmse));
      const bestM = Math.min.apply(null, ok.map((a) => a.ape_translation_m.max));
      const tr = table.insertRow();
      tr.insertCell().textContent = seq;
      D.configurations.forEach((cfg) => {
        const td = tr.insertCell();
        const a = rows.find((x) => x.configuration === cfg);
        if (!a) { td.textContent = '–'; return; }
        if (!a.ape_translation_m) { td.textContent = a.status === 'ok' ? 'n/a' : a.status; td.title = a.reason || ''; return; }
        const s = a.ape_translation_m;
        const r = document.createElement(s.rmse === bestR ? 'b' : 'span'); r.textContent = metres(s.rmse);
        const m = document.createElement(s.max === bestM ? 'b' : 'span'); m.textContent = metres(s.max);
        td.appendChild(r); td.appendChild(document.createTextNode(' / ')); td.appendChild(m);
      });
    });
    const traces = D.configurations.map((cfg) => {
      const rows = D.sequences.map((seq) => D.accuracy.find((a) => a.sequence === seq && a.configuration === cfg));
      return { type: 'bar', name: cfg, x: D.sequences, marker: { color: color(cfg) },
               y: rows.map((a) => (a && a.ape_translation_m) ? a.ape_translation_m.rmse : null) };
    });
    plot('APE RMSE per sequence', traces, { barmode: 'group', yaxis: { title: { text: 'RMSE (m)' } } });
  }

  function stagePlot() {
    el('h2', 'Time per stage');
    const stages = D.stage_columns.filter((s) => D.configurations.some((c) => D.stages[c] && D.stages[c][s]));
    if (stages.length === 0) { el('p', 'No stage times recorded.').className = 'note'; return; }
    const traces = D.configurations.filter((c) => D.stages[c]).map((cfg) => ({
      type: 'bar', name: cfg, x: stages, marker: { color: color(cfg) },
      y: stages.map((s) => D.stages[cfg][s] ? D.stages[cfg][s].mean_ms : null) }));
    plot('Mean time per stage (ms, log scale)', traces, { barmode: 'group', height: 460,
      yaxis: { type: 'log', title: { text: 'ms' } }, margin: { t: 40, l: 60, r: 20, b: 160 } });
  }

  function pooled(cfg, key) {
    let out = [];
    D.runs.filter((r) => r.configuration === cfg && r.resources).forEach((r) => { out = out.concat(r.resources[key].filter((v) => v !== null)); });
    return out;
  }

  function resourcePlots() {
    el('h2', 'Resources');
    [['cpu_percent', 'CPU (%; 100 % = one core)'], ['rss_mb', 'Resident memory (MB)'],
     ['gpu_util_percent', 'GPU utilisation (%)'], ['gpu_mem_mb', 'GPU memory (MB)']].forEach(([key, title]) => {
      const traces = D.configurations.map((cfg) => ({ type: 'box', name: cfg, y: pooled(cfg, key), marker: { color: color(cfg) }, boxpoints: false }))
        .filter((t) => t.y.length > 0);
      if (traces.length > 0) plot(title + ' distribution per configuration', traces, { showlegend: false });
      else if (key.startsWith('gpu')) { if (key === 'gpu_util_percent') el('p', 'GPU: unavailable (no NVIDIA driver) in these runs.').className = 'note'; }
    });
    const rtf = D.configurations.map((cfg) => D.resources[cfg] ? D.resources[cfg].realtime_factor_mean : null);
    plot('Real-time factor (data duration / wall time; > 1 is faster than real time)',
      [{ type: 'bar', x: D.configurations, y: rtf, marker: { color: D.configurations.map(color) } }], { showlegend: false });
  }

  function sweepPlots() {
    Object.keys(D.sweeps).forEach((name) => {
      const s = D.sweeps[name];
      el('h2', 'Robustness sweep: ' + name);
      const traces = Object.keys(s.configurations).map((cfg) => ({ type: 'scatter', mode: 'lines+markers', name: cfg,
        x: s.configurations[cfg].severity, y: s.configurations[cfg].rmse, line: { color: color(cfg) } }));
      plot('APE RMSE against ' + s.key, traces, { xaxis: { title: { text: s.key } }, yaxis: { title: { text: 'APE RMSE (m)' } } });
    });
  }

  function lines(runs, get, title, ytitle, extra) {
    const traces = [];
    runs.forEach((r) => { const t = get(r); if (t) traces.push(Object.assign({ type: 'scatter', mode: 'lines', name: r.configuration, line: { color: color(r.configuration) } }, t)); });
    if (extra) extra(runs).forEach((t) => traces.push(t));
    if (traces.length > 0) plot(title, traces, { yaxis: { title: { text: ytitle } }, xaxis: { title: { text: 'time (s)' } } });
  }

  function sequencePlots(seq) {
    const runs = D.runs.filter((r) => r.sequence === seq && r.status === 'ok');
    el('h2', 'Sequence ' + seq);
    D.runs.filter((r) => r.sequence === seq && r.status !== 'ok').forEach((r) => el('p', r.configuration + ': ' + r.status + (r.reason ? ' (' + r.reason + ')' : '')).className = 'note');
    mapView(runs);
    const withTraj = runs.filter((r) => r.trajectory);
    if (withTraj.length > 0) {
      const g = withTraj[0].trajectory;
      const cmax = Math.max.apply(null, withTraj.map((r) => r.trajectory.max));
      const traces = [{ type: 'scatter', mode: 'lines', name: 'ground truth', x: g.gt_x, y: g.gt_y, line: { color: '#444', dash: 'dot' } }];
      withTraj.forEach((r, i) => traces.push({ type: 'scatter', mode: 'markers', name: r.configuration + ' (colour: APE m)',
        x: r.trajectory.est_x, y: r.trajectory.est_y, visible: i === 0 ? true : 'legendonly',
        marker: { size: 4, color: r.trajectory.err, colorscale: 'Viridis', cmin: 0, cmax: cmax, showscale: i === 0,
                  colorbar: { title: { text: 'APE (m)' } } } }));
      plot('Trajectory (x-y, aligned) against ground truth, coloured by APE', traces,
        { height: 520, xaxis: { title: { text: 'x (m)' } }, yaxis: { title: { text: 'y (m)' }, scaleanchor: 'x' } });
      lines(withTraj, (r) => ({ x: r.trajectory.t, y: r.trajectory.err }), 'Position error over time', 'APE (m)');
      lines(withTraj, (r) => ({ x: r.trajectory.t, y: r.trajectory.yaw_err }), 'Yaw error over time', 'yaw error (deg)');
    }
    const withFrames = runs.filter((r) => r.frames && r.frames.t.length > 0);
    const has = (r, k) => r.frames[k].some((v) => v !== null);
    lines(withFrames, (r) => has(r, 'SparseMapSize') ? { x: r.frames.t, y: r.frames.SparseMapSize } : null, 'SparseMapSize over time', 'points');
    lines(withFrames, (r) => has(r, 'FeatureNum') ? { x: r.frames.t, y: r.frames.FeatureNum } : null, 'FeatureNum over time', 'features');
    lines(withFrames, (r) => has(r, 'inlier_matches') ? { x: r.frames.t, y: r.frames.inlier_matches, name: r.configuration + ' inlier' } : null,
      'Initial (dashed) vs inlier (solid) matches over time', 'matches',
      (rs) => rs.filter((r) => has(r, 'initial_matches')).map((r) => ({ type: 'scatter', mode: 'lines', name: r.configuration + ' initial',
        x: r.frames.t, y: r.frames.initial_matches, line: { color: color(r.configuration), dash: 'dash' } })));
    const withRes = runs.filter((r) => r.resources && r.resources.t_s.length > 0);
    lines(withRes, (r) => ({ x: r.resources.t_s, y: r.resources.cpu_percent }), 'CPU over time', 'CPU (%)');
    lines(withRes, (r) => ({ x: r.resources.t_s, y: r.resources.rss_mb }), 'Resident memory over time', 'RSS (MB)');
    lines(withRes, (r) => r.resources.gpu_mem_mb.some((v) => v !== null) ? { x: r.resources.t_s, y: r.resources.gpu_mem_mb } : null, 'GPU memory over time', 'MB');
  }

  accuracyTable();
  stagePlot();
  resourcePlots();
  sweepPlots();
  D.sequences.forEach(sequencePlots);

  // A 3-D view checks itself: the points its WebGL scene holds, the share of
  // its picture that is not background, the time it took.
  function checkMap(p, ms) {
    const scene = p.div._fullLayout.scene._scene;
    const counts = scene.glplot.objects.map((o) => o.pointCount || 0);
    p.div.setAttribute('data-map-expected', String(p.map.shown));
    p.div.setAttribute('data-map-drawn', String(Math.max.apply(null, counts.concat([0]))));
    p.div.setAttribute('data-map-render-ms', String(Math.round(ms)));
    return Plotly.toImage(p.div, { format: 'png', width: 600, height: 400 }).then((url) => new Promise((resolve) => {
      const img = new Image();
      img.onload = () => {
        const c = document.createElement('canvas');
        c.width = img.width; c.height = img.height;
        const g = c.getContext('2d');
        g.drawImage(img, 0, 0);
        const px = g.getImageData(0, 0, c.width, c.height).data;
        let ink = 0;
        for (let i = 0; i < px.length; i += 4) if (px[i] + px[i + 1] + px[i + 2] < 3 * 235) ink += 1;
        p.div.setAttribute('data-map-ink', (ink / (px.length / 4)).toFixed(4));
        resolve();
      };
      img.onerror = () => { p.div.setAttribute('data-map-ink', 'error'); resolve(); };
      img.src = url;
    }));
  }

  const status = document.getElementById('hy-status');
  status.setAttribute('data-total', String(plots.length));
  // The 2-D plots first, then each 3-D view on its own, timed from its newPlot to its first frame.
  const newPlot = (p) => Plotly.newPlot(p.div, p.traces, p.layout, { responsive: true });
  Promise.all(plots.filter((p) => !p.map).map(newPlot)).then(() => plots.filter((p) => p.map).reduce((chain, p) => chain.then(() => {
    const t0 = performance.now();
    return newPlot(p).then(() => new Promise((resolve) => requestAnimationFrame(() => resolve(checkMap(p, performance.now() - t0)))));
  }), Promise.resolve())).then(() => {
    let rendered = 0;
    plots.forEach((p) => { if (p.div.querySelector('svg.main-svg')) { rendered += 1; p.div.setAttribute('data-rendered', 'yes'); } });
    status.setAttribute('data-maps', String(plots.filter((p) => p.map).length));
    status.setAttribute('data-rendered', String(rendered));
  }).catch((err) => { status.setAttribute('data-error', String(err)); });
})();
)JS";

const char* const kPageTail = R"HTML(</script>
<p class="note">Made by hylivo report from run folders. Plots: plotly.js (MIT).</p>
</body>
</html>
)HTML";

}  // namespace hylivo::bench::detail
