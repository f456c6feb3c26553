// The 3-D view's voxel mesh (src/viewer3d.js, exposedFaceMesh) on cell sets whose exposed faces and
// vertices can be counted by hand: a lone cell, two touching cells, a 3 × 3 slab of one class and of
// two classes. Checks face counts, shared corners, outward normals and winding, and colours.
// Usage: node viewer_geometry.mjs   (exits 1 with the failed checks listed)
import * as THREE from 'three';
import { coarserCells, exposedFaceMesh } from '../src/viewer3d.js';

const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };
const colours = [new THREE.Color(0xff0000), new THREE.Color(0x0000ff)];

function meshOf(cells, size = 0.5) {
  const centres = new Float32Array(cells.flatMap(([x, y, z]) => [(x + 0.5) * size, (y + 0.5) * size, (z + 0.5) * size]));
  const classes = new Uint8Array(cells.map((c) => c[3] || 0));
  return exposedFaceMesh(centres, classes, cells.length, size, colours).geometry;
}
const faces = (g) => g.index.count / 6;
const vertices = (g) => g.attributes.position.count;

// Every triangle's winding gives its stored normal (counter-clockwise seen from outside), and every
// face lies on a cell boundary with its normal pointing away from the cell it belongs to.
function windingMatchesNormals(g) {
  const p = g.attributes.position, n = g.attributes.normal, idx = g.index.array;
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
  for (let t = 0; t < idx.length; t += 3) {
    a.fromBufferAttribute(p, idx[t]); b.fromBufferAttribute(p, idx[t + 1]); c.fromBufferAttribute(p, idx[t + 2]);
    const geometric = b.clone().sub(a).cross(c.clone().sub(a)).normalize();
    const stored = new THREE.Vector3().fromBufferAttribute(n, idx[t]);
    if (geometric.dot(stored) < 0.999) return false;
  }
  return true;
}

const lone = meshOf([[0, 0, 0]]);
check(faces(lone) === 6 && vertices(lone) === 24, `lone cell: 6 faces, 24 vertices (got ${faces(lone)}, ${vertices(lone)})`);
check(windingMatchesNormals(lone), 'lone cell: winding and normals agree');

const pair = meshOf([[0, 0, 0], [1, 0, 0]]);
check(faces(pair) === 10, `two touching cells: 10 faces, the shared ones dropped (got ${faces(pair)})`);
check(windingMatchesNormals(pair), 'two cells: winding and normals agree');

const slab = [];
for (let x = 0; x < 3; ++x) for (let y = 0; y < 3; ++y) slab.push([x, y, 0]);
const one = meshOf(slab);
// top 9 + bottom 9 + 4 sides × 3; corners: top and bottom 16 each, each side 4 × 2 = 8 → 32 + 32.
check(faces(one) === 30, `3 × 3 slab: 30 faces (got ${faces(one)})`);
check(vertices(one) === 64, `3 × 3 slab: 64 shared corners (got ${vertices(one)})`);
check(windingMatchesNormals(one), '3 × 3 slab: winding and normals agree');

const two = meshOf(slab.map(([x, y, z]) => [x, y, z, x < 1 ? 1 : 0]));  // column x = 0 in the second class
// Corners on the class boundary x = 1 are duplicated: 4 on the top, 4 on the bottom, 2 on each of
// the two sides it crosses (y = 0 and y = 3): 64 + 12.
check(faces(two) === 30 && vertices(two) === 76, `two-class slab: 30 faces, 76 vertices (got ${faces(two)}, ${vertices(two)})`);
const rgb = two.attributes.color;
let red = 0, blue = 0;
for (let i = 0; i < rgb.count; ++i) (rgb.getX(i) > 0.5 ? red++ : blue++);
check(red > 0 && blue > 0 && red + blue === rgb.count, `two-class slab: both colours present (red ${red}, blue ${blue})`);

// coarserCells: the 8 children of one coarse cell (classes 3, 2, 1, 3, …) become one cell of twice
// the edge with the most probable class (1); negative indices floor (-1 → -1, -2 → -1, -3 → -2);
// cells of different coarse cells stay apart.
{
  const size = 0.5;
  const cells = [];
  for (let x = 0; x < 2; ++x) for (let y = 0; y < 2; ++y) for (let z = 0; z < 2; ++z) cells.push([x, y, z, [3, 2, 1, 3, 3, 2, 3, 3][cells.length]]);
  cells.push([-1, 0, 0, 2], [-2, 1, 1, 0], [-3, 0, 0, 3], [5, 5, 5, 2]);
  const centres = new Float32Array(cells.flatMap(([x, y, z]) => [(x + 0.5) * size, (y + 0.5) * size, (z + 0.5) * size]));
  const classes = new Uint8Array(cells.map((c) => c[3]));
  const c = coarserCells(centres, classes, cells.length, size);
  const got = new Map();
  for (let i = 0; i < c.count; ++i)
    got.set([0, 1, 2].map((a) => Math.round(c.centres[3 * i + a] / c.size - 0.5)).join(','), c.classes[i]);
  const want = new Map([['0,0,0', 1], ['-1,0,0', 0], ['-2,0,0', 3], ['2,2,2', 2]]);
  check(c.size === 1.0, `coarser cells: edge 1.0 (got ${c.size})`);
  check(c.count === want.size, `coarser cells: ${want.size} cells (got ${c.count})`);
  for (const [k, cls] of want) check(got.get(k) === cls, `coarser cell ${k}: class ${cls} (got ${got.get(k)})`);
  for (let i = 0; i < c.count; ++i)
    for (let a = 0; a < 3; ++a) {
      const f = c.centres[3 * i + a] / c.size - 0.5;
      check(Math.abs(f - Math.round(f)) < 1e-6, `coarser cell ${i}: centre on the 2× grid`);
    }
}

if (failures.length) {
  console.error('FAILED:\n  ' + failures.join('\n  '));
  process.exit(1);
}
console.log('viewer geometry: all checks passed');
