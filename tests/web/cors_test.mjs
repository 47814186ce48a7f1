// A page of another site embeds the image API, in headless Debian chromium:
// two small static servers on loopback serve the same page from two
// origins (two ports), and `mcvr-server serve --cors-origin` names only the
// first. The page fetches a render of an unguarded volume and one of a
// volume guarded by a bearer token (its Authorization header makes the
// browser send an OPTIONS preflight first), draws each into a canvas and
// writes its X-Estimated-RMSE into the page. From the allowed origin both
// numbers are there and the canvases hold the images; from the other
// origin the browser lets the script read neither, although the server
// answered the unguarded render (CORS decides what a page may read).
//
// Usage: node cors_test.mjs MCVR_SERVER WORK_DIR
import http from 'node:http';
import { mkdirSync, rmSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { startServer } from './mcvr_server.mjs';

const [server, workDir] = process.argv.slice(2);
const CHROMIUM = '/usr/bin/chromium';
const TOKEN = 'page-token-1';
const SIZE = 64;
const QUERY = `width=${SIZE}&height=${SIZE}&azimuth=30&elevation=20&samples=64K`;

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

/// A 16^3 uint8 NRRD volume with no empty voxel, and its data file.
function writeVolume(dir, name) {
  const n = 16;
  const bytes = Buffer.alloc(n * n * n);
  for (let k = 0; k < n; ++k)
    for (let j = 0; j < n; ++j)
      for (let i = 0; i < n; ++i) bytes[(k * n + j) * n + i] = 1 + ((i * 7 + j * 3 + k * 5) % 50);
  writeFileSync(path.join(dir, `${name}.raw`), bytes);
  writeFileSync(path.join(dir, `${name}.nhdr`), `NRRD0004\ntype: uchar\ndimension: 3\n` +
    `sizes: ${n} ${n} ${n}\nspacings: 1 1 1\nencoding: raw\ndata file: ${name}.raw\n`);
}

// The embedding page: one fetch per volume, its image drawn into a
// canvas, its estimated error written into an <output> (or why not).
const PAGE = `<!doctype html>
<meta charset="utf-8"><title>an embedding site</title>
<img id="open-img"><canvas id="open-canvas" width="${SIZE}" height="${SIZE}"></canvas>
<output id="open-rmse" data-state="loading"></output>
<img id="guarded-img"><canvas id="guarded-canvas" width="${SIZE}" height="${SIZE}"></canvas>
<output id="guarded-rmse" data-state="loading"></output>
<script>
const api = new URLSearchParams(location.search).get('api');
async function show(volume, init) {
  const out = document.getElementById(volume + '-rmse');
  try {
    const response = await fetch(api + '/api/v1/volumes/' + volume + '/render?${QUERY}', init);
    if (!response.ok) throw new Error('HTTP ' + response.status);
    const rmse = response.headers.get('X-Estimated-RMSE');
    out.dataset.samples = response.headers.get('X-Samples');
    const img = document.getElementById(volume + '-img');
    img.src = URL.createObjectURL(await response.blob());
    await img.decode();
    const context = document.getElementById(volume + '-canvas').getContext('2d');
    context.drawImage(img, 0, 0);
    const pixels = context.getImageData(0, 0, ${SIZE}, ${SIZE}).data;
    let lit = 0;
    for (let i = 0; i < pixels.length; i += 4) if (pixels[i] > 0) ++lit;
    out.dataset.lit = lit;
    out.textContent = rmse === null ? 'unreadable' : rmse;
    out.dataset.state = 'done';
  } catch (e) {
    out.textContent = 'error: ' + e.message;
    out.dataset.state = 'error';
  }
}
show('open', {});
show('guarded', { headers: { Authorization: 'Bearer ${TOKEN}' } });
</script>
`;

/// A static server of PAGE on a free loopback port; resolves to its origin.
function pageServer() {
  const s = http.createServer((req, res) => {
    res.writeHead(200, { 'Content-Type': 'text/html; charset=utf-8', 'Cache-Control': 'no-store' });
    res.end(PAGE);
  });
  return new Promise((resolve) => s.listen(0, '127.0.0.1', () =>
    resolve({ server: s, origin: `http://127.0.0.1:${s.address().port}` })));
}

/// Renders both volumes once from node (no Origin) so that the page's
/// requests find their clouds built.
async function warm(base) {
  for (const volume of ['open', 'guarded']) {
    for (let i = 0; ; ++i) {
      const r = await fetch(`${base}/api/v1/volumes/${volume}/render?width=8&height=8`,
        { headers: { Authorization: `Bearer ${TOKEN}` } });
      await r.arrayBuffer();
      if (r.status === 200) break;
      if (r.status !== 503 || i > 600) throw new Error(`warming ${volume}: HTTP ${r.status}`);
      await new Promise((done) => setTimeout(done, 100));
    }
  }
}

async function readings(browser, pageOrigin, api) {
  const page = await browser.newPage();
  page.on('pageerror', (e) => fail(`page error: ${e}`));
  await page.goto(`${pageOrigin}/embed.html?api=${encodeURIComponent(api)}`);
  await page.waitForFunction(() => ['open', 'guarded'].every((v) =>
    document.getElementById(v + '-rmse').dataset.state !== 'loading'), null, { timeout: 30000 });
  const result = {};
  for (const volume of ['open', 'guarded']) {
    const out = page.locator(`#${volume}-rmse`);
    result[volume] = { text: await out.textContent(), state: await out.getAttribute('data-state'),
      lit: Number(await out.getAttribute('data-lit')), samples: await out.getAttribute('data-samples') };
  }
  await page.close();
  return result;
}

function requestsOf(log, method, volume) {
  return log.filter((e) => e.event === 'request' && e.method === method &&
    e.target.startsWith(`/api/v1/volumes/${volume}/render?${QUERY}`)).map((e) => e.status);
}

async function main() {
  const started = Date.now();
  rmSync(workDir, { recursive: true, force: true });
  const dataDir = path.join(workDir, 'data');
  mkdirSync(dataDir, { recursive: true });
  writeVolume(dataDir, 'open');
  writeVolume(dataDir, 'guarded');
  const tokens = path.join(workDir, 'tokens.json');
  writeFileSync(tokens, JSON.stringify({ volumes: { guarded: [TOKEN] } }));
  const allowed = await pageServer();
  const other = await pageServer();
  const mcvr = await startServer(server, ['--data', dataDir, '--cache', path.join(workDir, 'cache'),
    '--tokens', tokens, '--cors-origin', allowed.origin, '--render-cloud-samples', '256K']);
  const api = `http://127.0.0.1:${mcvr.port}`;
  let browser;
  try {
    await warm(api);
    browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ['--no-sandbox'] });

    const seen = await readings(browser, allowed.origin, api);
    for (const volume of ['open', 'guarded']) {
      const r = seen[volume];
      console.log(`${allowed.origin} (allowed), ${volume}: X-Estimated-RMSE "${r.text}", ` +
                  `X-Samples ${r.samples}, ${r.lit} lit pixels of ${SIZE * SIZE}`);
      if (r.state !== 'done') fail(`${volume} from the allowed origin: ${r.text}`);
      if (!/^\d+(\.\d+)?$/.test(r.text) || !(Number(r.text) > 0))
        fail(`${volume}: X-Estimated-RMSE "${r.text}" is not a positive number`);
      if (r.samples !== '65536') fail(`${volume}: X-Samples ${r.samples}, expected 65536`);
      if (!(r.lit > SIZE * SIZE / 20)) fail(`${volume}: the canvas holds ${r.lit} lit pixels`);
    }

    const blocked = await readings(browser, other.origin, api);
    for (const volume of ['open', 'guarded']) {
      const r = blocked[volume];
      console.log(`${other.origin} (not allowed), ${volume}: "${r.text}"`);
      if (r.state !== 'error' || /\d/.test(r.text))
        fail(`${volume} from an origin not allowed: the page read "${r.text}"`);
    }

    const log = mcvr.log();
    const preflights = requestsOf(log, 'OPTIONS', 'guarded');
    console.log(`preflights of the guarded render: ${JSON.stringify(preflights)}; ` +
                `unguarded GETs: ${JSON.stringify(requestsOf(log, 'GET', 'open'))}`);
    if (!preflights.includes(204)) fail('no preflight of the guarded render was answered 204');
    if (!preflights.includes(403)) fail('the other origin\'s preflight was not refused with 403');
    if (requestsOf(log, 'GET', 'guarded').length !== 1)
      fail('the guarded render was fetched other than once (only the allowed page may send it)');
    if (requestsOf(log, 'GET', 'open').filter((s) => s === 200).length < 2)
      fail('the unguarded render was not served to both pages');
  } finally {
    if (browser) await browser.close();
    mcvr.child.kill('SIGTERM');
    allowed.server.close();
    other.server.close();
  }
  console.log(`cors test ${process.exitCode ? 'FAILED' : 'passed'} in ${((Date.now() - started) / 1000).toFixed(1)} s`);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
