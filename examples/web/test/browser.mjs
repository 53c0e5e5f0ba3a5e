// Shared by the browser tests: starts `giv serve` on a free port and headless Chromium through
// puppeteer-core (installed by tests into the build tree: examples/web/test/setup.sh).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

export function env(name, fallback) {
  const v = process.env[name];
  if (v === undefined || v === '') {
    if (fallback === undefined) throw new Error(`${name} is not set`);
    return fallback;
  }
  return v;
}

// `giv serve DIR --port 0 --player PLAYER`; resolves {url, close}.
export function serve(giv, dir, player) {
  return new Promise((resolve, reject) => {
    const p = spawn(giv, ['serve', dir, '--port', '0', '--player', player], { stdio: ['ignore', 'pipe', 'inherit'] });
    let out = '';
    process.on('exit', () => p.kill());
    p.stdout.on('data', (d) => {
      out += d;
      const m = /http:\/\/127\.0\.0\.1:(\d+)\//.exec(out);
      if (m) resolve({ url: `http://127.0.0.1:${m[1]}`, close: () => p.kill() });
    });
    p.on('exit', (code) => reject(new Error(`giv serve exited (${code}): ${out}`)));
  });
}

// Flags: --headless=new; no sandbox (tests may run as root in CI containers); no GPU here, so
// WebGL2 runs on SwiftShader (software), which Chromium only allows with
// --enable-unsafe-swiftshader; WebCodecs' H.264 decoding is software (FFmpeg) in Debian's build.
export const CHROMIUM_FLAGS = ['--headless=new', '--no-sandbox', '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--disable-dev-shm-usage',
  '--no-first-run', '--no-default-browser-check', '--window-size=800,600'];

// Exits 77 (ctest: skipped) with the reason when the set-up could not install puppeteer-core.
function skipUnlessReady(modules) {
  const skipFile = process.env.GIV_WEB_SKIP_FILE;
  if (skipFile && fs.existsSync(skipFile)) {
    console.log(`SKIP: ${fs.readFileSync(skipFile, 'utf8').trim()}`);
    process.exit(77);
  }
  if (!fs.existsSync(path.join(modules, 'puppeteer-core'))) {
    console.log(`SKIP: puppeteer-core is not installed in ${modules} (run the browser_setup test)`);
    process.exit(77);
  }
}

export async function launch() {
  const modules = env('GIV_WEB_NODE_MODULES');
  skipUnlessReady(modules);
  const require = createRequire(path.join(path.resolve(modules), 'x.js'));
  const puppeteer = require('puppeteer-core');
  const browser = await puppeteer.launch({ executablePath: env('GIV_CHROMIUM', '/usr/bin/chromium'),
    args: CHROMIUM_FLAGS.concat((process.env.GIV_CHROMIUM_EXTRA_FLAGS || '').split(' ').filter(Boolean)),
    headless: true, protocolTimeout: 120000 });
  return browser;
}

export async function openPage(browser, url, logs) {
  const page = await browser.newPage();
  await page.setViewport({ width: 800, height: 600 });
  page.on('console', (m) => logs && logs.push(`console.${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => logs && logs.push(`pageerror: ${e.message}`));
  await page.goto(url, { waitUntil: 'load' });
  return page;
}

export function check(cond, message, failures) {
  if (!cond) failures.push(message);
  console.log(`${cond ? 'ok  ' : 'FAIL'} ${message}`);
}
