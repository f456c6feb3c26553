// Opens a sonarmap report.html in headless Debian Chromium (WebGL through SwiftShader, no GPU) and
// checks what a person would look at: the 3-D canvas shows the map in many colours and changes when
// the camera moves; every section's plots and images are there; the console shows no errors.
// Usage: node check_report.mjs REPORT.html SCREENSHOT_DIR [--fps-seconds S]
// Prints one JSON line of measurements; exits 1 with the failed checks listed.
import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [reportPath, shotDir] = process.argv.slice(2);
const fpsSeconds = Number(process.argv[process.argv.indexOf('--fps-seconds') + 1] || 0) || 3;
if (!reportPath || !shotDir) {
  console.error('usage: node check_report.mjs REPORT.html SCREENSHOT_DIR [--fps-seconds S]');
  process.exit(2);
}
mkdirSync(shotDir, { recursive: true });
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist'],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
const consoleErrors = [];
const requests = [];
page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
page.on('pageerror', (e) => consoleErrors.push(String(e)));
page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) requests.push(r.url()); });

await page.goto(pathToFileURL(resolve(reportPath)).href);
await page.waitForFunction(() => window.sonarmapViewer && window.sonarmapViewer.stats.frames >= 1, null, { timeout: 120000 });

// Distinct colours of the WebGL canvas (preserveDrawingBuffer keeps the last frame readable).
const canvasColours = () => page.evaluate(() => {
  const c = window.sonarmapViewer.renderer.domElement;
  const copy = document.createElement('canvas');
  copy.width = c.width; copy.height = c.height;
  const g = copy.getContext('2d');
  g.drawImage(c, 0, 0);
  const px = g.getImageData(0, 0, copy.width, copy.height).data;
  const colours = new Set();
  let sum = 0;
  for (let i = 0; i < px.length; i += 4) { colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]); sum += px[i] * (i % 997) + px[i + 1]; }
  return { distinct: colours.size, signature: sum };
});
const canvas = page.locator('#view3d canvas');
await canvas.scrollIntoViewIfNeeded();
// page.screenshot with a clip: an element screenshot waits for the canvas to be 'stable', which a
// continuously rendering WebGL canvas never is.
const shootCanvas = async (path) => page.screenshot({ path, clip: await canvas.boundingBox() });
const before = await canvasColours();
await shootCanvas(`${shotDir}/view3d_before.png`);

// Orbit for fpsSeconds and count rendered frames: first as a user sees it (a large map draws its
// coarser mesh while the camera moves), then with the full mesh throughout.
const orbitFps = (seconds, motionLod) => page.evaluate(async ([seconds, motionLod]) => {
  const v = window.sonarmapViewer;
  v.setMotionLod(motionLod);
  const start = performance.now();
  const f0 = v.stats.frames, c0 = v.stats.coarse_frames;
  while (performance.now() - start < seconds * 1000) {
    v.orbit(0.02);
    await new Promise((r) => requestAnimationFrame(r));
  }
  const fps = (v.stats.frames - f0) / ((performance.now() - start) / 1000);
  v.setMotionLod(true);
  return { fps, coarse: v.stats.coarse_frames - c0, frames: v.stats.frames - f0 };
}, [seconds, motionLod]);
const moving = await orbitFps(fpsSeconds, true);
const full = await orbitFps(fpsSeconds, false);
const fps = moving.fps;
// After the last move the view settles back to the full mesh.
await page.waitForTimeout(600);
await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
const lod = await page.evaluate(() => ({ detail: window.sonarmapViewer.detail(), coarse_cells: window.sonarmapViewer.stats.coarse_cells,
                                        stated: document.querySelector('section[data-section="view3d"]').textContent.includes('While the camera moves') }));
check(lod.stated === lod.coarse_cells > 0, `the page ${lod.stated ? 'states' : 'does not state'} a level of detail while moving, with ${lod.coarse_cells} coarse cells`);
check(lod.detail === 'full', `the view did not return to the full mesh after the camera stopped (${lod.detail})`);
check(full.coarse === 0, `with the motion level of detail off, ${full.coarse} frames were drawn coarse`);
if (lod.coarse_cells > 0) check(moving.coarse > 0.5 * moving.frames, `orbiting drew only ${moving.coarse} of ${moving.frames} frames coarse`);
const after = await canvasColours();
await shootCanvas(`${shotDir}/view3d_after.png`);
await page.screenshot({ path: `${shotDir}/report_page.png`, fullPage: true });

const content = await page.evaluate(() => {
  const sections = [...document.querySelectorAll('section[data-section]')].map((s) => s.dataset.section);
  const images = [...document.querySelectorAll('img')].map((i) => ({ label: i.alt, ok: i.complete && i.naturalWidth > 0 }));
  const plots = document.querySelectorAll('svg.plot').length;
  const shown = window.sonarmapViewer ? JSON.parse(document.getElementById('sonarmap-data').textContent).voxels.shown : 0;
  return { sections, images, plots, shown };
});

check(before.distinct >= 20, `3-D canvas shows only ${before.distinct} distinct colours (want ≥ 20)`);
check(before.signature !== after.signature, '3-D canvas did not change when the camera moved');
for (const s of ['summary', 'quality', 'route', 'slices', 'view3d', 'frames', 'model'])
  check(content.sections.includes(s), `section ${s} missing`);
check(content.plots >= 1, 'no plot on the page');
check(content.images.length > 0, 'no image on the page');
for (const i of content.images) check(i.ok, `image not decoded: ${i.label}`);
check(content.shown > 0, 'no voxels in the 3-D view');
check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(' | ')}`);
check(requests.length === 0, `the page fetched from the network: ${requests.join(', ')}`);

console.log(JSON.stringify({ fps: Number(fps.toFixed(1)), fps_full_detail: Number(full.fps.toFixed(1)), coarse_cells_while_moving: lod.coarse_cells,
                             distinct_colours: before.distinct, images: content.images.length,
                             plots: content.plots, cells_shown: content.shown, console_errors: consoleErrors.length }));
await browser.close();
if (failures.length) {
  console.error('FAIL:\n  ' + failures.join('\n  '));
  process.exit(1);
}
