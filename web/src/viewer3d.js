// The report's interactive 3-D view: occupied voxels as one mesh of their exposed faces, coloured by source
// B's probability classes, the vehicle track, the planned path and the ground-truth objects as
// wireframes. The C++ side has already reduced the voxels to the budget the page states.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export function decodeFloat32(b64) {
  const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  return new Float32Array(bytes.buffer, 0, bytes.byteLength / 4);
}
export function decodeUint8(b64) {
  return Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
}

function polyline(points, colour, group) {
  if (!points || points.length < 2) return;
  const geometry = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
  group.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour })));
}

// The occupied cells as one non-instanced mesh of their exposed faces only: a face shared by two
// occupied cells is never seen. Software WebGL (SwiftShader, no GPU) is bound by vertex work here:
// on the 6-frame lakebed report (14 k cells, 2.5 exposed faces per cell) one instanced box per cell
// drew 3.8 frames per second, this mesh 11.7 (docs/report.md, "Large maps in the browser").
const FACE_AXES = [[1, 2], [2, 0], [0, 1]];  // for a normal along axis a: (u, v) with u × v = a
export function exposedFaceMesh(centres, classes, count, size, colours) {
  const keyOf = (x, y, z) => `${Math.round(x / size)},${Math.round(y / size)},${Math.round(z / size)}`;
  const occupied = new Set();
  for (let i = 0; i < count; ++i) occupied.add(keyOf(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]));
  const positions = [], normals = [], rgb = [], indices = [];
  const vertexOf = new Map();
  const half = size / 2;
  const corners = [[-1, -1], [1, -1], [1, 1], [-1, 1]];
  for (let i = 0; i < count; ++i) {
    const c = [centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]];
    const colour = colours[classes[i]];
    for (let axis = 0; axis < 3; ++axis)
      for (const sign of [1, -1]) {
        const n = [0, 0, 0];
        n[axis] = sign;
        if (occupied.has(keyOf(c[0] + n[0] * size, c[1] + n[1] * size, c[2] + n[2] * size))) continue;
        const [u, w] = FACE_AXES[axis];
        const order = sign > 0 ? corners : [...corners].reverse();  // counter-clockwise seen from outside
        const quad = order.map(([cu, cw]) => {
          const p = [...c];
          p[axis] += sign * half;
          p[u] += cu * half;
          p[w] += cw * half;
          // Coplanar neighbours of one class share their corners: a flat bed needs ~1 vertex per face, not 4.
          const key = `${keyOf(2 * p[0], 2 * p[1], 2 * p[2])},${axis},${sign},${classes[i]}`;
          let index = vertexOf.get(key);
          if (index === undefined) {
            index = positions.length / 3;
            vertexOf.set(key, index);
            positions.push(...p);
            normals.push(...n);
            rgb.push(colour.r, colour.g, colour.b);
          }
          return index;
        });
        indices.push(quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]);
      }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  geometry.setAttribute('normal', new THREE.Float32BufferAttribute(normals, 3));
  geometry.setAttribute('color', new THREE.Float32BufferAttribute(rgb, 3));
  geometry.setIndex(indices);
  return new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ vertexColors: true }));
}

// One level coarser: cells of twice the edge, each taking its most probable child's class (the
// lowest class index, the rule app/report/voxel_cells.cpp merges by). The view draws these while the
// camera moves, where software WebGL is too slow for the full mesh of a large map, and the full
// mesh again when it stops. Centres are (i + 0.5) * size, as the C++ side writes them.
export function coarserCells(centres, classes, count, size) {
  const merged = new Map();
  for (let i = 0; i < count; ++i) {
    const j = [0, 1, 2].map((a) => Math.floor(Math.round(centres[3 * i + a] / size - 0.5) / 2));
    const key = `${j[0]},${j[1]},${j[2]}`;
    const prev = merged.get(key);
    if (prev === undefined || classes[i] < prev.cls) merged.set(key, { j, cls: classes[i] });
  }
  const out = { centres: new Float32Array(3 * merged.size), classes: new Uint8Array(merged.size), count: merged.size, size: 2 * size };
  let k = 0;
  for (const { j, cls } of merged.values()) {
    for (let a = 0; a < 3; ++a) out.centres[3 * k + a] = (j[a] + 0.5) * out.size;
    out.classes[k++] = cls;
  }
  return out;
}

// Above this many cells the view switches to the coarser mesh while the camera moves: at the 6-frame
// lakebed's 14 k cells the full mesh orbited at 9–11 fps on the shared machine, at 40 k at 5 fps.
export const MOTION_LOD_MIN_CELLS = 8000;
const SETTLE_MS = 250;  // the full mesh returns this long after the last camera move

export function createViewer(container, data) {
  const width = container.clientWidth || 900;
  const height = 560;
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(width, height);
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x0b1e2d);
  const up = data.world_frame === 'NED' ? new THREE.Vector3(0, 0, -1) : new THREE.Vector3(0, 0, 1);
  const camera = new THREE.PerspectiveCamera(50, width / height, 0.05, 5000);
  camera.up.copy(up);
  scene.add(new THREE.AmbientLight(0xffffff, 0.45));
  const sun = new THREE.DirectionalLight(0xffffff, 0.9);
  sun.position.copy(up.clone().multiplyScalar(2).add(new THREE.Vector3(1, 0.6, 0)));
  scene.add(sun);

  const content = new THREE.Group();
  scene.add(content);
  const v = data.voxels;
  const bounds = new THREE.Box3();
  let fullMesh = null, coarseMesh = null;
  const stats = { frames: 0, coarse_frames: 0, coarse_cells: 0 };
  if (v && v.shown > 0) {
    const centres = decodeFloat32(v.positions_b64);
    const classes = decodeUint8(v.classes_b64);
    const colours = v.classes.map((c) => new THREE.Color(c.colour));
    fullMesh = exposedFaceMesh(centres, classes, v.shown, v.cell_size_m, colours);
    content.add(fullMesh);
    if (v.shown > MOTION_LOD_MIN_CELLS) {
      const coarse = coarserCells(centres, classes, v.shown, v.cell_size_m);
      coarseMesh = exposedFaceMesh(coarse.centres, coarse.classes, coarse.count, coarse.size, colours);
      coarseMesh.visible = false;
      content.add(coarseMesh);
      stats.coarse_cells = coarse.count;
      stats.coarse_cell_size_m = coarse.size;
    }
    for (let i = 0; i < v.shown; ++i) bounds.expandByPoint(new THREE.Vector3(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]));
  }
  polyline(data.track, 0x40c0ff, content);
  polyline(data.path, 0x30ff60, content);
  for (const o of data.objects || []) {
    const seg = decodeFloat32(o.segments_b64);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(seg, 3));
    content.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.6 })));
  }
  for (const p of data.track || []) bounds.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
  if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));

  const centre = bounds.getCenter(new THREE.Vector3());
  const radius = Math.max(1, bounds.getSize(new THREE.Vector3()).length() / 2);
  // Depth cue: far voxels fade towards the water colour, so overlapping structures read apart.
  scene.fog = new THREE.Fog(0x0b1e2d, radius * 0.8, radius * 4.5);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  const side = new THREE.Vector3(1, -1, 0).normalize();
  camera.position.copy(centre).add(side.multiplyScalar(radius * 1.6)).add(up.clone().multiplyScalar(radius * 0.9));
  controls.update();

  // Renders on demand (when the camera moves), not in a loop: an idle report costs nothing, which
  // matters with software WebGL. The browser test orbits the camera and reads the frame count.
  let pending = false;
  function requestRender() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => {
      pending = false;
      renderer.render(scene, camera);
      stats.frames += 1;
      if (coarseMesh && coarseMesh.visible) stats.coarse_frames += 1;
    });
  }
  // A camera move: the coarse mesh until the camera has been still for SETTLE_MS.
  let motionLod = true, settle = null;
  function showDetail(full) {
    if (!coarseMesh) return;
    fullMesh.visible = full;
    coarseMesh.visible = !full;
  }
  function moved() {
    if (coarseMesh && motionLod) {
      showDetail(false);
      clearTimeout(settle);
      settle = setTimeout(() => { showDetail(true); requestRender(); }, SETTLE_MS);
    }
    requestRender();
  }
  controls.addEventListener('change', moved);
  requestRender();
  // For measurements: false keeps the full mesh while moving.
  function setMotionLod(on) {
    motionLod = on;
    if (!on) { clearTimeout(settle); showDetail(true); requestRender(); }
  }
  const detail = () => (coarseMesh && coarseMesh.visible ? 'coarse' : 'full');

  // Orbits the camera about the target by `radians` (used by the browser test; a user drags).
  function orbit(radians) {
    const offset = camera.position.clone().sub(controls.target);
    offset.applyAxisAngle(up, radians);
    camera.position.copy(controls.target).add(offset);
    camera.lookAt(controls.target);
    moved();
  }
  return { renderer, camera, controls, stats, orbit, setMotionLod, detail };
}
