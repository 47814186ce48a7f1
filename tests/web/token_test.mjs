// The web viewer and a guarded volume, in headless Debian chromium: the
// real `mcvr-server serve --tokens` on loopback over the repository's data/
// folder. Without a token the page shows the token field and the server's
// refusal; with a wrong one it says the token was refused; with the right
// one it lists the volume and refines its image to the budget. The token is
// never in the page's address.
//
// Usage: node token_test.mjs MCVR_SERVER DATA_DIR WORK_DIR
import { mkdirSync, rmSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { startServer } from './mcvr_server.mjs';

const [server, dataDir, workDir] = process.argv.slice(2);
const CHROMIUM = '/usr/bin/chromium';
const VOLUME = 'engine';
const TOKEN = 'viewer-s3cret';
const SAMPLES = 65536;

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

async function state(page, want) {
  await page.waitForFunction((s) => document.getElementById('view').dataset.state === s, want,
                             { timeout: 60000 });
  return page.locator('#status').textContent();
}

async function main() {
  const started = Date.now();
  rmSync(workDir, { recursive: true, force: true });
  mkdirSync(workDir, { recursive: true });
  const tokens = path.join(workDir, 'tokens.json');
  writeFileSync(tokens, JSON.stringify({ volumes: { [VOLUME]: [TOKEN] } }));
  const { child, port } = await startServer(server, ['--data', dataDir, '--tokens', tokens,
    '--cache', path.join(workDir, 'cache'), '--render-cloud-samples', '1048576']);
  const base = `http://127.0.0.1:${port}`;
  let browser;
  try {
    browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ['--no-sandbox'] });
    const page = await browser.newPage({ viewport: { width: 700, height: 500 } });
    page.on('pageerror', (e) => fail(`page error: ${e}`));

    // 1. No token: the refusal, and the field to enter one.
    await page.goto(`${base}/?volume=${VOLUME}&size=64&samples=${SAMPLES}`);
    const refused = await state(page, 'error');
    console.log(`without a token: "${refused}"`);
    if (!refused.includes('no token')) fail(`the refusal says "${refused}"`);
    if (!(await page.locator('#token').isVisible())) fail('the token field is not shown');
    const listed = await page.locator('#volume option').allTextContents();
    if (listed.some((t) => t.includes('×'))) fail(`the list shows a guarded volume: ${listed}`);

    // 2. A wrong token is refused and said to be the one entered.
    await page.fill('#token', 'wrong');
    await page.press('#token', 'Enter');
    await page.waitForFunction(() => document.getElementById('status').textContent.includes('token entered'),
                               null, { timeout: 30000 });
    console.log(`a wrong token: "${await page.locator('#status').textContent()}"`);

    // 3. The right token: listed with its dimensions, and refined to the budget.
    await page.fill('#token', TOKEN);
    await page.press('#token', 'Enter');
    await state(page, 'done');
    const samples = await page.locator('#view').getAttribute('data-samples');
    if (samples !== String(SAMPLES)) fail(`the view shows ${samples} samples, not ${SAMPLES}`);
    const options = await page.locator('#volume option').allTextContents();
    if (!options.some((t) => t.startsWith(`${VOLUME} (`))) fail(`the list is ${options}`);
    if (page.url().includes(TOKEN)) fail(`the address holds the token: ${page.url()}`);
    console.log(`with the token: ${samples} samples; the list: ${options.join(', ')}`);
  } finally {
    if (browser) await browser.close();
    child.kill('SIGTERM');
  }
  console.log(`token test ${process.exitCode ? 'FAILED' : 'passed'} in ${((Date.now() - started) / 1000).toFixed(1)} s`);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
