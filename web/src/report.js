// Builds report.html's page from the JSON the sonarmap binary embedded in it
// (<script id="sonarmap-data" type="application/json">). Everything the page shows is in that
// document; nothing is fetched.
import { stackedStagePlot, curvePlot } from './plots.js';
import { createViewer } from './viewer3d.js';

const STAGE_COLOURS = ['#4e79a7', '#f28e2b', '#e15759', '#76b7b2', '#59a14f', '#edc948', '#b07aa1', '#ff9da7'];

function h(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

function section(id, title, ...children) {
  return h('section', { 'data-section': id }, h('h2', {}, title), ...children);
}

function table(rows) {
  const t = h('table', {});
  for (const [k, v] of rows) t.append(h('tr', {}, h('th', {}, k), h('td', {}, v)));
  return t;
}

function image(img) {
  return h('figure', {}, h('img', { src: `data:image/png;base64,${img.png_b64}`, alt: img.label, 'data-image': img.label }),
           h('figcaption', {}, img.label));
}

function format(v) {
  if (typeof v === 'number') return Number.isInteger(v) ? v.toLocaleString('en') : v.toPrecision(4);
  if (v === null || v === undefined) return 'n/a';
  return typeof v === 'object' ? JSON.stringify(v) : String(v);
}

function details(summary, obj) {
  return h('details', {}, h('summary', {}, summary), h('pre', {}, JSON.stringify(obj, null, 2)));
}

function summarySection(d) {
  const s = d.summary;
  const rows = [['frames', format(s.frames)], ['dataset', s.dataset || 'n/a'],
                ['mean time per frame', `${(1000 * s.per_frame_mean_s).toFixed(2)} ms`]];
  for (const [k, v] of Object.entries(s.map || {})) rows.push([`map: ${k.replaceAll('_', ' ')}`, format(v)]);
  const stages = (s.stages || []).map((st, i) => ({ name: st.name, colour: STAGE_COLOURS[i % STAGE_COLOURS.length], values: st.values }));
  return section('summary', 'Run summary', table(rows), stackedStagePlot(stages, 'Time per frame by stage'),
                 details('Every parameter', s.parameters || {}));
}

function qualitySection(d) {
  const q = d.quality;
  if (!q) return section('quality', 'Map quality', h('p', {}, 'No evaluation: the run has no ground truth (evaluation.json).'));
  const parts = [table(q.headline.map((r) => [r.label, format(r.value)]))];
  if (q.precision_recall && q.precision_recall.length)
    parts.push(curvePlot([{ name: 'map', colour: '#e15759', points: q.precision_recall.map((p) => [p.recall, p.precision]) }],
                         'Precision–recall over the occupancy threshold', 'recall', 'precision'));
  if (q.objects && q.objects.length)
    parts.push(h('h3', {}, 'Objects'),
               table(q.objects.map((o) => [o.name, o.found ? `found, horizontal error ${format(o.error_m)} m` : 'missed'])));
  parts.push(details('Full evaluation', q.evaluation));
  return section('quality', 'Map quality', ...parts);
}

function routeSection(d) {
  const p = d.plan;
  if (!p) return section('route', 'Route', h('p', {}, 'No plan: run `sonarmap plan MAP ... -o RUN/path.json` to add one.'));
  const c = p.clearance_m || {};
  const rows = [['result', p.success ? 'path found' : `no path: ${p.message || ''}`],
                ['start → goal', `${JSON.stringify(p.start)} → ${JSON.stringify(p.goal)}`],
                ['vehicle radius + margin', `${format(p.radius_m)} m + ${format(p.margin_m)} m`],
                ['path length / straight line', `${format(p.path_length_m)} m / ${format(p.straight_line_length_m)} m`],
                ['clearance along the path (map ESDF): min / mean', `${format(c.min)} m / ${format(c.mean)} m`],
                ['planning time', `${format(1000 * (p.planning_time_s || 0))} ms`]];
  return section('route', 'Route', table(rows), details('Full plan report', p));
}

function imagesSection(id, title, note, images) {
  if (!images || !images.length) return section(id, title, h('p', {}, note || 'Not available for this run.'));
  return section(id, title, ...(note ? [h('p', {}, note)] : []), h('div', { class: 'images' }, ...images.map(image)));
}

function viewSection(d) {
  const v = d.voxels;
  const classes = v.classes.map((c) => h('span', { class: 'swatch', style: `background:${c.colour}` }, c.name));
  const note = v.shown < v.total_occupied
    ? `Showing ${format(v.shown)} cells of ${format(v.cell_size_m)} m (voxels merged ${v.coarsening}×${v.coarsening}×${v.coarsening}, ` +
      `each cell coloured by its most probable voxel) for ${format(v.total_occupied)} occupied voxels of ${format(v.voxel_size_m)} m.`
    : `Showing all ${format(v.total_occupied)} occupied voxels of ${format(v.voxel_size_m)} m.`;
  const container = h('div', { id: 'view3d' });
  const noteElement = h('p', {}, note);
  const s = section('view3d', '3-D map', noteElement, h('p', {}, 'Probability classes (source B): ', ...classes,
                    ' · track: blue · planned path: green · ground truth: white wireframe. Drag to orbit, scroll to zoom.'), container);
  return { element: s, container, note: noteElement };
}

function main() {
  const d = JSON.parse(document.getElementById('sonarmap-data').textContent);
  const root = document.getElementById('report');
  root.append(h('h1', {}, d.title || 'sonarmap report'));
  root.append(summarySection(d));
  root.append(qualitySection(d));
  root.append(routeSection(d));
  root.append(imagesSection('slices', 'Slices', 'Horizontal slices of the map (occupancy log-odds: blue free, white unknown, red occupied) and of the ESDF.', d.slices));
  const view = viewSection(d);
  root.append(view.element);
  root.append(imagesSection('frames', 'Sample frames', 'Raw sonar image, the detected returns the mapper used, and the Bayesian image where a learned model is given.', d.frames));
  root.append(imagesSection('model', 'Sensor model', 'Elevation levels of the probability tensor of one frame (log-odds).', d.tensor));
  window.sonarmapViewer = createViewer(view.container, d);
  const st = window.sonarmapViewer.stats;
  if (st.coarse_cells > 0)
    view.note.append(` While the camera moves, the view draws ${format(st.coarse_cells)} cells of ${format(st.coarse_cell_size_m)} m ` +
                     '(the same merge once more) and returns to this detail when it stops.');
}

main();
