// Browser test: every conformance vector is decoded in headless Chromium (libdec in WebAssembly,
// H.264 by WebCodecs) and each frame's mesh MD5, computed in the page, must equal test.json's.
// Usage: node conformance_test.mjs VECTORS_DIR   (env: GIV, GIV_WEB_DIR, GIV_WEB_NODE_MODULES)
import fs from 'node:fs';
import path from 'node:path';
import { serve, launch, openPage, check, env } from './browser.mjs';

const vectors = path.resolve(process.argv[2]);
const srv = await serve(env('GIV'), vectors, env('GIV_WEB_DIR'));
const browser = await launch();
const failures = [];
const notDecoded = [];
let decoded = 0;
try {
  const logs = [];
  const page = await openPage(browser, `${srv.url}/player/?paused=1`, logs);
  for (const id of fs.readdirSync(vectors).sort()) {
    const jsonPath = path.join(vectors, id, 'test.json');
    if (!fs.existsSync(jsonPath)) continue;
    const want = JSON.parse(fs.readFileSync(jsonPath, 'utf8'));
    const got = await page.evaluate(async (u) => {
      try { return { ok: await window.givPlayer.request({ type: 'conformance', url: u }) }; } catch (e) { return { error: e.message }; }
    }, `/${id}/stream.giv`);
    if (got.error) {
      if (/cannot decode tier/.test(got.error)) { notDecoded.push(`${id}: ${got.error}`); continue; }
      check(false, `${id}: ${got.error}`, failures);
      continue;
    }
    let frames = 0, bad = 0;
    for (const wt of want.tiers) {
      const gt = got.ok.tiers.find((t) => t.tier === wt.tier);
      for (const wf of wt.frames) {
        const gf = gt && gt.frames.find((f) => f.frame === wf.frame);
        ++frames;
        if (!gf || gf.mesh !== wf.mesh || gf.vertices !== wf.vertices || gf.triangles !== wf.triangles) {
          ++bad;
          console.log(`  ${id} tier ${wt.tier} frame ${wf.frame}: page ${gf ? `${gf.mesh} (${gf.vertices} v, ${gf.triangles} t)` : 'no mesh'}, expected ${wf.mesh} (${wf.vertices} v, ${wf.triangles} t)`);
        }
      }
      const extra = gt ? gt.frames.length - wt.frames.length : 0;
      if (extra) { ++bad; console.log(`  ${id} tier ${wt.tier}: ${extra} frames more than expected`); }
    }
    ++decoded;
    check(bad === 0, `${id}: ${frames - bad}/${frames} mesh MD5s computed in the page equal test.json`, failures);
  }
  for (const n of notDecoded) console.log(`not decoded by this browser: ${n}`);
  check(decoded > 0, `${decoded} vectors decoded in the browser, ${notDecoded.length} refused by its WebCodecs`, failures);
  if (failures.length) console.log(logs.join('\n'));
} finally {
  await browser.close();
  srv.close();
}
process.exit(failures.length ? 1 : 0);
