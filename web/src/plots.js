// Small SVG plots for the report: stacked per-frame stage times and line curves (precision–recall).
// Plain SVG keeps the report light and readable without a charting library.

const NS = 'http://www.w3.org/2000/svg';

function el(name, attrs, parent) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function axes(svg, box, xLabel, yLabel, xMax, yMax) {
  const { x0, y0, w, h } = box;
  el('line', { x1: x0, y1: y0 + h, x2: x0 + w, y2: y0 + h, stroke: '#444' }, svg);
  el('line', { x1: x0, y1: y0, x2: x0, y2: y0 + h, stroke: '#444' }, svg);
  for (let i = 0; i <= 4; ++i) {
    const yv = (yMax * i) / 4;
    const y = y0 + h - (h * i) / 4;
    el('line', { x1: x0 - 4, y1: y, x2: x0, y2: y, stroke: '#444' }, svg);
    el('text', { x: x0 - 6, y: y + 4, 'text-anchor': 'end', 'font-size': 11 }, svg).textContent = formatTick(yv);
    const xv = (xMax * i) / 4;
    const x = x0 + (w * i) / 4;
    el('text', { x, y: y0 + h + 14, 'text-anchor': 'middle', 'font-size': 11 }, svg).textContent = formatTick(xv);
  }
  el('text', { x: x0 + w / 2, y: y0 + h + 30, 'text-anchor': 'middle', 'font-size': 12 }, svg).textContent = xLabel;
  const t = el('text', { x: 14, y: y0 + h / 2, 'text-anchor': 'middle', 'font-size': 12,
                         transform: `rotate(-90 14 ${y0 + h / 2})` }, svg);
  t.textContent = yLabel;
}

function formatTick(v) {
  if (v === 0) return '0';
  if (Math.abs(v) >= 100) return v.toFixed(0);
  if (Math.abs(v) >= 1) return v.toFixed(1);
  return v.toPrecision(2);
}

function legend(svg, x, y, entries) {
  entries.forEach(([label, colour], i) => {
    el('rect', { x, y: y + i * 16, width: 10, height: 10, fill: colour }, svg);
    el('text', { x: x + 14, y: y + i * 16 + 9, 'font-size': 11 }, svg).textContent = label;
  });
}

// stages: [{name, colour, values: [per frame]}]; values in seconds, drawn in milliseconds.
export function stackedStagePlot(stages, title) {
  const svg = el('svg', { width: 720, height: 300, class: 'plot', 'data-plot': 'stage-times' });
  const box = { x0: 60, y0: 24, w: 520, h: 230 };
  const n = stages.length ? stages[0].values.length : 0;
  const totals = new Array(n).fill(0);
  for (const s of stages) s.values.forEach((v, i) => { totals[i] += v * 1000; });
  const yMax = Math.max(1e-6, ...totals) * 1.05;
  el('text', { x: box.x0, y: 14, 'font-size': 13, 'font-weight': 'bold' }, svg).textContent = title;
  axes(svg, box, 'frame', 'time per frame (ms)', n, yMax);
  const bw = n ? box.w / n : 0;
  const base = new Array(n).fill(0);
  for (const s of stages) {
    s.values.forEach((v, i) => {
      const hv = (v * 1000 * box.h) / yMax;
      const y = box.y0 + box.h - ((base[i] * box.h) / yMax) - hv;
      el('rect', { x: box.x0 + i * bw, y, width: Math.max(bw - 0.5, 0.5), height: Math.max(hv, 0), fill: s.colour }, svg);
      base[i] += v * 1000;
    });
  }
  legend(svg, box.x0 + box.w + 16, box.y0, stages.map((s) => [s.name, s.colour]));
  return svg;
}

// curves: [{name, colour, points: [[x, y], ...]}], axes from 0 to 1.
export function curvePlot(curves, title, xLabel, yLabel) {
  const svg = el('svg', { width: 480, height: 320, class: 'plot', 'data-plot': 'curve' });
  const box = { x0: 60, y0: 24, w: 300, h: 250 };
  el('text', { x: box.x0, y: 14, 'font-size': 13, 'font-weight': 'bold' }, svg).textContent = title;
  axes(svg, box, xLabel, yLabel, 1, 1);
  for (const c of curves) {
    const d = c.points.map(([x, y], i) =>
      `${i ? 'L' : 'M'}${(box.x0 + x * box.w).toFixed(1)},${(box.y0 + box.h - y * box.h).toFixed(1)}`).join(' ');
    el('path', { d, fill: 'none', stroke: c.colour, 'stroke-width': 2 }, svg);
    for (const [x, y] of c.points)
      el('circle', { cx: box.x0 + x * box.w, cy: box.y0 + box.h - y * box.h, r: 2.5, fill: c.colour }, svg);
  }
  legend(svg, box.x0 + box.w + 16, box.y0, curves.map((c) => [c.name, c.colour]));
  return svg;
}
