// Browser test on a real sequence (GIV_DATA's samba encoded at tier 128 by the set-up): the
// pipeline's frame rate in the page (decode + reconstruct + draw, fast mode), a screenshot of the
// player compared with a reference silhouette rendered here from the native decoder's mesh of the
// same frame (kept as samba_player.png / samba_reference.json in the build tree), seeking to every
// segment, and the reconstruction speed of libdec in WebAssembly against native libdec on the
// same pictures, in the same run.
// Usage: node samba_test.mjs DIR OUT_DIR  (DIR holds samba128.giv)  env: GIV, GIV_WEB_DIR,
// GIV_WEB_NODE_MODULES, GIV_RECONSTRUCT_TIME (the native timing program)
import fs from 'node:fs';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { serve, launch, openPage, check, env } from './browser.mjs';
import { readPly, silhouette } from './ply.mjs';

const dir = path.resolve(process.argv[2]);
const out = path.resolve(process.argv[3]);
fs.mkdirSync(out, { recursive: true });
const giv = env('GIV');
if (!fs.existsSync(path.join(dir, 'samba128.giv'))) {
  console.log(`SKIP: no ${path.join(dir, 'samba128.giv')}: the set-up encodes it from GIV_DATA/samba (set GIV_DATA)`);
  process.exit(77);
}
const srv = await serve(giv, dir, env('GIV_WEB_DIR'));
const browser = await launch();
const failures = [];
const logs = [];
const T = 120000;
try {
  // 1. frame rate of the whole pipeline, measured in the page
  let page = await openPage(browser, `${srv.url}/player/?src=/samba128.giv&tier=0&fast=1`, logs);
  await page.waitForFunction(() => window.givPlayer.ended || window.givPlayer.error, { timeout: T });
  let s = await page.evaluate(() => ({ error: window.givPlayer.error, log: window.givPlayer.log, info: window.givPlayer.info, first: window.givPlayer.firstFrame, stats: window.givPlayer.stats }));
  check(!s.error, `samba128.giv plays (${s.error || 'no error'})`, failures);
  const n = s.log.length;
  const fps = n > 1 ? (1000 * (n - 1)) / (s.log[n - 1].t - s.log[0].t) : 0;
  check(n === s.info.frameCount, `all ${s.info.frameCount} frames shown (${n})`, failures);
  const mean = (f) => s.log.reduce((a, e) => a + f(e), 0) / Math.max(1, n);
  const load = fs.readFileSync('/proc/loadavg', 'utf8').split(' ')[0];
  console.log(`MEASURE draw ${mean((e) => e.drawMs).toFixed(2)} ms/frame on the main thread (upload + WebGL2 on SwiftShader), worker latency decode->mesh ${mean((e) => e.timing.latencyMs).toFixed(1)} ms, load average ${load}`);
  console.log(`MEASURE pipeline_fps ${fps.toFixed(1)} (decode + reconstruct + draw of ${n} frames, 128x128, in headless Chromium; reconstruct ${s.stats.reconstructMs.toFixed(3)} ms/frame, picture copy ${s.stats.copyMs.toFixed(3)} ms/frame)`);
  // The target is 30 frames/s (issue 19); on a machine shared with other jobs the figure drops,
  // so the test fails only below GIV_WEB_MIN_FPS (default 5: a broken pipeline) and says so.
  const minFps = Number(process.env.GIV_WEB_MIN_FPS || 5);
  console.log(`${fps >= 30 ? 'ok  ' : 'NOTE'} Samba 128 at ${fps.toFixed(1)} frames/s ${fps >= 30 ? '>=' : '<'} 30 (the target)`);
  check(fps >= minFps, `Samba 128 at ${fps.toFixed(1)} frames/s >= ${minFps} (GIV_WEB_MIN_FPS)`, failures);
  check(s.first.bytesFetched < s.first.size, `first frame after ${s.first.bytesFetched} of ${s.first.size} bytes`, failures);
  await page.close();

  // 2. screenshot at a frame, paused, against the native decoder's silhouette
  const F = 75;
  page = await openPage(browser, `${srv.url}/player/?src=/samba128.giv&tier=0&paused=1`, logs);
  await page.waitForFunction(() => window.givPlayer.log.length > 0 || window.givPlayer.error, { timeout: T });
  await page.evaluate((f) => window.givPlayer.seek(f), F);
  await page.waitForFunction((f) => (window.givPlayer.current && window.givPlayer.current.frame === f) || window.givPlayer.error, { timeout: T }, F);
  await new Promise((r) => setTimeout(r, 300));
  const shot = path.join(out, 'samba_player.png');
  await page.screenshot({ path: shot });
  const view = await page.evaluate(() => {
    const r = window.givPlayer.renderer;
    const m = r.readMask();
    return { mvp: r.matrices().mvp, width: m.width, height: m.height, mask: Array.from(m.mask) };
  });
  const dec = path.join(out, 'samba_native');
  fs.rmSync(dec, { recursive: true, force: true });
  execFileSync(giv, ['decode', path.join(dir, 'samba128.giv'), '-o', dec, '--frames', `${F}:${F + 1}`], { stdio: 'ignore' });
  const mesh = readPly(path.join(dec, `frame_${String(F).padStart(5, '0')}.ply`));
  const ref = silhouette(mesh, view.mvp, view.width, view.height);
  let inter = 0, uni = 0, area = 0, refArea = 0;
  for (let i = 0; i < ref.length; ++i) {
    area += view.mask[i];
    refArea += ref[i];
    inter += view.mask[i] & ref[i];
    uni += view.mask[i] | ref[i];
  }
  const iou = uni ? inter / uni : 0;
  fs.writeFileSync(path.join(out, 'samba_reference.json'), JSON.stringify({ frame: F, width: view.width, height: view.height, playerArea: area, referenceArea: refArea, iou }));
  const cover = area / (view.width * view.height);
  check(cover > 0.01 && cover < 0.9, `screenshot ${shot} is not blank: the performer covers ${(100 * cover).toFixed(1)}% of the view`, failures);
  check(iou >= 0.9, `silhouette in place: intersection over union with the native reference render ${iou.toFixed(3)} >= 0.9`, failures);

  // 3. seek to every segment
  const segs = await page.evaluate(() => window.givPlayer.segments);
  let seekOk = 0;
  for (const seg of segs) {
    const target = seg.firstFrame + Math.floor(seg.frameCount / 2);
    await page.evaluate((f) => window.givPlayer.seek(f), target);
    await page.waitForFunction((f) => (window.givPlayer.current && window.givPlayer.current.frame === f && window.givPlayer.gen >= 0) || window.givPlayer.error, { timeout: T }, target);
    ++seekOk;
  }
  check(seekOk === segs.length, `seeked into all ${segs.length} segments`, failures);

  // 4. reconstruction speed: WebAssembly in the page against native libdec, same pictures
  const reps = 10;
  const wasm = await page.evaluate((r) => window.givPlayer.request({ type: 'bench', url: '/samba128.giv', tier: 0, reps: r }), reps);
  const native = JSON.parse(execFileSync(env('GIV_RECONSTRUCT_TIME'), [path.join(dir, 'samba128.giv'), '--tier', '0', '--reps', String(reps)]).toString());
  console.log(`MEASURE reconstruct_ms wasm ${wasm.msPerFrame.toFixed(4)} native ${native.ms_per_frame.toFixed(4)} ratio ${(wasm.msPerFrame / native.ms_per_frame).toFixed(2)} (${wasm.frames} pictures x ${reps}, ${wasm.vertices.toFixed(0)} vertices per frame)`);
  check(wasm.frames === native.frames && wasm.frames > 0, `both reconstructed the same ${wasm.frames} pictures`, failures);
  await page.close();
} catch (e) {
  check(false, `test aborted: ${e.message}`, failures);
} finally {
  if (failures.length) console.log(logs.slice(-40).join('\n'));
  await browser.close();
  srv.close();
}
process.exit(failures.length ? 1 : 0);
