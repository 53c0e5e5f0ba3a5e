// Browser test of the player on `giv synth` output (no real data needed): streaming start before
// the whole file is fetched, seeking to every segment through the index, a manual and an
// automatic tier switch at a segment start, orbit controls, statistics on screen, and damaged
// files showing an error in the page instead of hanging.
// Usage: node player_test.mjs DIR   (DIR holds synth.giv: tiers 64,32, 8-frame segments; the
// test writes damaged copies next to it) env: GIV, GIV_WEB_DIR, GIV_WEB_NODE_MODULES
import fs from 'node:fs';
import path from 'node:path';
import { serve, launch, openPage, check, env } from './browser.mjs';

const dir = path.resolve(process.argv[2]);
const file = path.join(dir, 'synth.giv');
const bytes = fs.readFileSync(file);
// damaged copies: truncated in the middle; a flipped byte in the middle (a CRC mismatch); junk
fs.writeFileSync(path.join(dir, 'truncated.giv'), bytes.subarray(0, Math.floor(bytes.length / 2)));
const flipped = Buffer.from(bytes);
flipped[Math.floor(bytes.length / 3)] ^= 0x40;
fs.writeFileSync(path.join(dir, 'flipped.giv'), flipped);
fs.writeFileSync(path.join(dir, 'junk.giv'), Buffer.from('this is not a GIV file at all, just some text\n'.repeat(50)));

const srv = await serve(env('GIV'), dir, env('GIV_WEB_DIR'));
const browser = await launch();
const failures = [];
const logs = [];
const T = 60000;
const state = (page) => page.evaluate(() => {
  const p = window.givPlayer;
  return { error: p.error, log: p.log, firstFrame: p.firstFrame, segments: p.segments, info: p.info,
    ended: p.ended, stats: p.stats, seen: p.segmentsSeen };
});
try {
  // 1. streaming start, statistics, end of stream
  let page = await openPage(browser, `${srv.url}/player/?src=/synth.giv&tier=0&chunk=16384`, logs);
  await page.waitForFunction(() => window.givPlayer.firstFrame || window.givPlayer.error, { timeout: T });
  let s = await state(page);
  check(!s.error, `plays synth.giv (${s.error || 'no error'})`, failures);
  check(s.firstFrame && s.firstFrame.bytesFetched < s.firstFrame.size,
    `first frame shown after fetching ${s.firstFrame && s.firstFrame.bytesFetched} of ${s.firstFrame && s.firstFrame.size} bytes (range requests)`, failures);
  const statsText = await page.$eval('#stats', (e) => e.textContent);
  check(/tier\s+0: 64x64/.test(statsText) && /reconstruct/.test(statsText) && /range requests/.test(statsText),
    `statistics on screen: ${JSON.stringify(statsText.split('\n')[0])}`, failures);
  await page.waitForFunction(() => window.givPlayer.ended || window.givPlayer.error, { timeout: T });
  s = await state(page);
  const frames = s.log.map((e) => e.frame);
  check(frames.length === s.info.frameCount && frames.every((f, i) => f === i),
    `played all ${s.info.frameCount} frames in order (${frames.length} shown)`, failures);

  // 2. seek to every segment (through the index), paused: the frame shown is the one asked for
  await page.evaluate(() => window.givPlayer.pause());
  const segs = s.segments;
  check(segs.length >= 3, `${segs.length} segments in the index`, failures);
  for (const seg of segs) {
    const target = seg.firstFrame + Math.min(seg.frameCount - 1, 3);
    const before = (await state(page)).log.length;
    await page.evaluate((f) => window.givPlayer.seek(f), target);
    await page.waitForFunction((n) => window.givPlayer.log.length > n || window.givPlayer.error, { timeout: T }, before);
    const after = await state(page);
    const shown = after.log[after.log.length - 1];
    check(!after.error && shown.frame === target, `seek to frame ${target} (segment at byte ${seg.offset}) shows frame ${shown.frame}`, failures);
  }
  // play from a seek position
  await page.evaluate(() => { window.givPlayer.seek(20); window.givPlayer.play(); });
  await page.waitForFunction(() => window.givPlayer.ended || window.givPlayer.error, { timeout: T });
  s = await state(page);
  const tailFrames = s.log.slice(s.log.findLastIndex((e) => e.frame === 20)).map((e) => e.frame);
  check(tailFrames.length === s.info.frameCount - 20, `played frames 20..${s.info.frameCount - 1} after the seek (${tailFrames.length} frames)`, failures);

  // 3. orbit controls: a drag turns the view, so the picture changes
  const m0 = await page.evaluate(() => Array.from(window.givPlayer.renderer.readMask().mask).reduce((a, b) => a + b, 0));
  await page.mouse.move(400, 300);
  await page.mouse.down();
  await page.mouse.move(520, 260, { steps: 5 });
  await page.mouse.up();
  await new Promise((r) => setTimeout(r, 300));
  const orbit = await page.evaluate(() => ({ yaw: window.givPlayer.renderer.yaw, area: Array.from(window.givPlayer.renderer.readMask().mask).reduce((a, b) => a + b, 0) }));
  check(orbit.yaw !== 0 && orbit.area !== m0, `orbit: a drag turned the view (yaw ${orbit.yaw.toFixed(2)}, silhouette ${m0} -> ${orbit.area} pixels)`, failures);
  await page.close();

  // 4. manual tier switch while playing: the new tier starts at a segment start
  page = await openPage(browser, `${srv.url}/player/?src=/synth.giv&tier=0`, logs);
  await page.waitForFunction(() => window.givPlayer.log.length >= 3 || window.givPlayer.error, { timeout: T });
  await page.evaluate(() => window.givPlayer.setTier(1));
  await page.waitForFunction(() => window.givPlayer.ended || window.givPlayer.error, { timeout: T });
  s = await state(page);
  let sw = s.log.findIndex((e) => e.tier === 1);
  const starts = new Set(s.segments.map((g) => g.firstFrame));
  check(sw > 0 && starts.has(s.log[sw].frame) && s.log.slice(sw).every((e) => e.tier === 1),
    `manual tier 0 -> 1 took effect at frame ${sw > 0 ? s.log[sw].frame : '-'} (a segment start: ${sw > 0 && starts.has(s.log[sw].frame)})`, failures);
  check(s.log.every((e, i) => e.frame === i), `no frame lost or repeated across the tier switch (${s.log.length} frames shown)`, failures);
  if (!s.log.every((e, i) => e.frame === i)) console.log('  shown:', s.log.map((e) => `${e.frame}@${e.tier}`).join(' '));
  await page.close();

  // 5. automatic tier choice by measured throughput: 70 ms of extra work per frame makes tier 0
  // too slow for 30 fps, so the player steps down at the next segment start
  page = await openPage(browser, `${srv.url}/player/?src=/synth.giv&tier=auto&throttle=70`, logs);
  await page.waitForFunction(() => window.givPlayer.ended || window.givPlayer.error, { timeout: 2 * T });
  s = await state(page);
  sw = s.log.findIndex((e) => e.tier !== s.log[0].tier);
  check(s.log[0].tier === 0 && sw > 0 && starts.has(s.log[sw].frame),
    `auto: started at tier ${s.log[0].tier}, measured ${s.stats.measuredFps && s.stats.measuredFps.toFixed(1)} frames/s, switched to tier ${sw > 0 ? s.log[sw].tier : '-'} at frame ${sw > 0 ? s.log[sw].frame : '-'} (segment start)`, failures);
  await page.close();

  // 6. damaged files: an error message in the page, no hang
  for (const [name, why] of [['truncated.giv', 'truncated'], ['flipped.giv', 'a flipped byte'], ['junk.giv', 'not a GIV file'], ['missing.giv', 'no such file']]) {
    page = await openPage(browser, `${srv.url}/player/?src=/${name}`, logs);
    let msg = null;
    try {
      await page.waitForFunction(() => window.givPlayer.error || window.givPlayer.ended, { timeout: 20000 });
      msg = await page.evaluate(() => window.givPlayer.error && document.getElementById('error').textContent);
    } catch (e) { msg = null; }
    const visible = await page.$eval('#error', (e) => getComputedStyle(e).display !== 'none');
    check(!!msg && visible, `${name} (${why}): the page shows "${msg}"`, failures);
    await page.close();
  }
} catch (e) {
  check(false, `test aborted: ${e.message}`, failures);
} finally {
  if (failures.length) console.log(logs.slice(-40).join('\n'));
  await browser.close();
  srv.close();
}
process.exit(failures.length ? 1 : 0);
