// End-to-end test of the web viewer in headless Debian chromium: starts the
// real `mcvr-server serve` on loopback over the repository's data/ folder,
// loads the page, waits for the progressive stream to finish refining,
// screenshots the image element and compares it with the offline
// `mcvr-server render` of the same cloud, view and samples; drags the image
// and checks the new azimuth and image; switches to shaded and checks that
// the image changes; shift-drags a window and compares the image with the
// offline render of the server's cloud of that window.
//
// Usage: node viewer_test.mjs MCVR_SERVER DATA_DIR WORK_DIR
import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { inflateSync } from 'node:zlib';
import path from 'node:path';
import { chromium } from 'playwright-core';

const [server, dataDir, workDir] = process.argv.slice(2);
const CHROMIUM = '/usr/bin/chromium';
const VOLUME = 'engine';
const SIZE = 256;
const SAMPLES = 500000;      // the stream's budget: its last frame has exactly these
const CLOUD = 1 << 20;       // --render-cloud-samples: small enough to build in seconds
const DRAG_PIXELS = 40;      // to the right: +0.5 degree of azimuth per pixel
// The screenshot shows the PNG's gray levels unchanged (an 8-bit sRGB
// image, shown 1:1, no scaling); the bound leaves room for one gray level
// of colour-management rounding on every pixel and nothing more.
const MAX_RMS_GRAY = 1.0;

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

// ---- PNG decoding (8-bit gray, gray+alpha, RGB, RGBA; no interlace) ----
function decodePng(buffer) {
  let at = 8;
  let width = 0, height = 0, colorType = 0, depth = 0;
  const data = [];
  while (at < buffer.length) {
    const length = buffer.readUInt32BE(at);
    const type = buffer.toString('latin1', at + 4, at + 8);
    const chunk = buffer.subarray(at + 8, at + 8 + length);
    if (type === 'IHDR') {
      width = chunk.readUInt32BE(0);
      height = chunk.readUInt32BE(4);
      depth = chunk[8];
      colorType = chunk[9];
      if (chunk[12] !== 0) throw new Error('interlaced PNG');
    } else if (type === 'IDAT') {
      data.push(chunk);
    }
    at += 12 + length;
  }
  if (depth !== 8) throw new Error(`PNG bit depth ${depth}, expected 8`);
  const channels = { 0: 1, 4: 2, 2: 3, 6: 4 }[colorType];
  const raw = inflateSync(Buffer.concat(data));
  const stride = width * channels;
  const pixels = new Uint8Array(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? pixels[y * stride + x - channels] : 0;
      const b = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      let predicted = 0;
      if (filter === 1) predicted = a;
      else if (filter === 2) predicted = b;
      else if (filter === 3) predicted = (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        predicted = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      pixels[y * stride + x] = (line[x] + predicted) & 255;
    }
  }
  return { width, height, channels, pixels };
}

/// The image's first channel (gray for X-ray) and whether R = G = B everywhere.
function grayOf(image) {
  const gray = new Float64Array(image.width * image.height);
  let neutral = true;
  for (let i = 0; i < gray.length; ++i) {
    const p = image.pixels.subarray(i * image.channels, (i + 1) * image.channels);
    gray[i] = p[0];
    if (image.channels >= 3 && (p[1] !== p[0] || p[2] !== p[0])) neutral = false;
  }
  return { gray, neutral };
}

function rms(a, b) {
  let sum = 0;
  for (let i = 0; i < a.length; ++i) sum += (a[i] - b[i]) ** 2;
  return Math.sqrt(sum / a.length);
}

// ---- the server ----
function startServer() {
  const child = spawn(server, ['serve', '--data', dataDir, '--cache', path.join(workDir, 'cache'),
    '--port', '0', '--render-cloud-samples', String(CLOUD)], { stdio: ['ignore', 'ignore', 'pipe'] });
  return new Promise((resolve, reject) => {
    let text = '';
    child.stderr.on('data', (bytes) => {
      text += bytes;
      const m = text.match(/"event":"listening"[^\n]*"port":(\d+)/);
      if (m) resolve({ child, port: Number(m[1]) });
    });
    child.on('exit', (code) => reject(new Error(`mcvr-server exited (${code}):\n${text}`)));
  });
}

async function cloudFile(base, density = '') {
  // The cloud the image routes render from: 16-bit positions in 64K chunks.
  const target = `${base}/api/v1/volumes/${VOLUME}/cloud?samples=${CLOUD}&coding=plain&chunks=64K` +
                 (density ? `&${density}` : '');
  for (let i = 0; i < 600; ++i) {
    const status = await (await fetch(target)).json();
    if (status.state === 'ready') {
      const bytes = Buffer.from(await (await fetch(base + status.url)).arrayBuffer());
      const file = path.join(workDir, density ? 'mapped.mcpc' : 'cloud.mcpc');
      writeFileSync(file, bytes);
      return file;
    }
    if (status.state === 'failed' || status.error) throw new Error(JSON.stringify(status));
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error('the cloud was not ready within 60 s');
}

function offlineGray(cloud, azimuth, elevation) {
  const out = path.join(workDir, `offline_${path.basename(cloud)}_${azimuth}_${elevation}.png`);
  execFileSync(server, ['render', cloud, '--size', `${SIZE}x${SIZE}`, '--azimuth', String(azimuth),
    '--elevation', String(elevation), '--samples', String(SAMPLES), '-o', out], { stdio: 'pipe' });
  return grayOf(decodePng(readFileSync(out))).gray;
}

async function finished(page, azimuth) {
  await page.waitForFunction((a) => {
    const img = document.getElementById('view');
    return img.dataset.state === 'done' && img.dataset.azimuth === a;
  }, azimuth.toFixed(2), { timeout: 30000 });
  const img = page.locator('#view');
  const box = await img.boundingBox();
  // An image at a fractional position would be resampled by the compositor.
  if (box.x % 1 || box.y % 1 || box.width !== SIZE || box.height !== SIZE)
    fail(`the image is laid out at ${JSON.stringify(box)}, not on whole pixels at ${SIZE}x${SIZE}`);
  return { shot: decodePng(await img.screenshot()), samples: await img.getAttribute('data-samples') };
}

function compare(label, shot, want) {
  const { gray, neutral } = grayOf(shot);
  if (shot.width !== SIZE || shot.height !== SIZE) fail(`${label}: screenshot ${shot.width}x${shot.height}`);
  if (!neutral) fail(`${label}: the X-ray screenshot is not gray`);
  const d = rms(gray, want);
  const lit = want.filter((v) => v > 0).length;
  console.log(`${label}: RMS difference ${d.toFixed(4)} gray levels over ${gray.length} pixels ` +
              `(${lit} non-zero in the offline image)`);
  if (lit < want.length / 20) fail(`${label}: the offline image is nearly empty`);
  if (!(d <= MAX_RMS_GRAY)) fail(`${label}: RMS difference ${d} > ${MAX_RMS_GRAY}`);
  return gray;
}

async function main() {
  const started = Date.now();
  rmSync(workDir, { recursive: true, force: true });
  mkdirSync(workDir, { recursive: true });
  const { child, port } = await startServer();
  const base = `http://127.0.0.1:${port}`;
  let browser;
  try {
    const cloud = await cloudFile(base);
    browser = await chromium.launch({ executablePath: CHROMIUM, headless: true,
      args: ['--no-sandbox', '--force-color-profile=srgb'] });
    const page = await browser.newPage({ viewport: { width: 700, height: 500 }, deviceScaleFactor: 1 });
    page.on('pageerror', (e) => fail(`page error: ${e}`));

    // 1. The first view, refined to its budget.
    await page.goto(`${base}/?volume=${VOLUME}&size=${SIZE}&samples=${SAMPLES}&azimuth=30&elevation=20`);
    const first = await finished(page, 30);
    if (first.samples !== String(SAMPLES)) fail(`first view shows ${first.samples} samples`);
    const shown = await page.locator('#samples').textContent();
    if (!shown.includes(SAMPLES.toLocaleString('en'))) fail(`readout says "${shown}"`);
    const firstGray = compare('azimuth 30', first.shot, offlineGray(cloud, 30, 20));

    // 2. Drag right: the azimuth grows by 0.5 degree a pixel, then refines again.
    const box = await page.locator('#view').boundingBox();
    const x = box.x + box.width / 2, y = box.y + box.height / 2;
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x + DRAG_PIXELS, y, { steps: 8 });
    await page.mouse.up();
    const azimuth = 30 + 0.5 * DRAG_PIXELS;
    const dragged = await finished(page, azimuth);
    const elevation = await page.locator('#view').getAttribute('data-elevation');
    if (elevation !== '20.00') fail(`a horizontal drag changed the elevation to ${elevation}`);
    const draggedGray = compare(`azimuth ${azimuth}`, dragged.shot, offlineGray(cloud, azimuth, 20));
    if (rms(firstGray, draggedGray) < 2) fail('the dragged view looks like the first');

    // 3. Shaded: a colour image of the same view, unlike the X-ray one.
    await page.selectOption('#mode', 'shaded');
    await page.waitForFunction(() => document.getElementById('view').dataset.state !== 'done');
    const shaded = await finished(page, azimuth);
    const { gray: shadedGray, neutral } = grayOf(shaded.shot);
    const change = rms(shadedGray, draggedGray);
    console.log(`shaded: RMS change from the X-ray image ${change.toFixed(2)} gray levels`);
    if (neutral) fail('the shaded image is gray');
    if (change < 5) fail(`the shaded image differs from the X-ray one by only ${change}`);

    // 4. Back to X-ray, then a shift-drag sets a window (across: wider,
    // down: a higher level), drawn once the drag ends.
    await page.selectOption('#mode', 'xray');
    await finished(page, azimuth);
    await page.keyboard.down('Shift');
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x + 60, y + 40, { steps: 6 });
    await page.mouse.up();
    await page.keyboard.up('Shift');
    await page.waitForFunction(() => {
      const img = document.getElementById('view');
      return img.dataset.state === 'done' && (img.dataset.density || '').startsWith('window=');
    }, null, { timeout: 60000 });
    const windowed = await finished(page, azimuth);
    const density = await page.locator('#view').getAttribute('data-density');
    const address = new URL(page.url()).searchParams;
    console.log(`window drag: ${density}`);
    if (address.get('density') !== 'window' || `window=${encodeURIComponent(address.get('window'))}` !== density)
      fail(`the address ${page.url()} does not hold the window ${density}`);
    const readout = await page.locator('#window').textContent();
    if (!readout.includes('level')) fail(`the readout shows no window: "${readout}"`);
    const mapped = await cloudFile(base, density);
    const windowedGray = compare(`window ${density}`, windowed.shot,
                                 offlineGray(mapped, azimuth, 20));
    if (rms(windowedGray, draggedGray) < 2) fail('the windowed image looks like the plain one');
  } finally {
    if (browser) await browser.close();
    child.kill('SIGTERM');
  }
  console.log(`viewer test ${process.exitCode ? 'FAILED' : 'passed'} in ${((Date.now() - started) / 1000).toFixed(1)} s`);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
