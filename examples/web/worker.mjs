// The web player's worker: fetches a .giv by HTTP range requests, parses it with libdec
// (WebAssembly), decodes the H.264 access units with WebCodecs VideoDecoder, reconstructs each
// picture into a mesh with libdec and posts the mesh (positions, indices, normals) to the page.
// Everything but drawing runs here, off the main thread.
import { GivLib, GivError, Status } from './giv_dec_api.mjs';
import { meshMd5 } from './md5.mjs';

const libPromise = GivLib.load();

// ---- HTTP range source ---------------------------------------------------------------------
class RangeSource {
  constructor(url) {
    this.url = url;
    this.size = null;
    this.bytes = 0; // fetched so far
    this.seconds = 0; // spent fetching
    this.requests = 0;
  }
  // Bytes [start, end) of the file (end clamped to its size once known).
  async read(start, end) {
    if (this.size !== null) end = Math.min(end, this.size);
    const t0 = performance.now();
    let r;
    try {
      r = await fetch(this.url, { headers: { Range: `bytes=${start}-${end - 1}` }, cache: 'no-store' });
    } catch (e) {
      throw new Error(`${this.url}: cannot fetch (${e.message})`);
    }
    if (r.status === 416) throw new Error(`${this.url}: range ${start}-${end - 1} outside the file`);
    if (r.status !== 206 && r.status !== 200) throw new Error(`${this.url}: HTTP ${r.status}`);
    let data = new Uint8Array(await r.arrayBuffer());
    if (r.status === 206) {
      const m = /\/(\d+)$/.exec(r.headers.get('Content-Range') || '');
      if (m) this.size = Number(m[1]);
    } else { // the server ignored Range: keep the slice asked for
      this.size = data.length;
      data = data.subarray(start, Math.min(end, data.length));
    }
    this.requests++;
    this.bytes += data.length;
    this.seconds += (performance.now() - t0) / 1000;
    return data;
  }
}

// codec string avc1.PPCCLL from the SPS of an Annex B access unit (null if there is none).
function codecFromAnnexB(au) {
  for (let i = 0; i + 6 < au.length; ++i) {
    if (au[i] === 0 && au[i + 1] === 0 && au[i + 2] === 1 && (au[i + 3] & 0x1f) === 7) {
      const hex = (v) => v.toString(16).padStart(2, '0');
      return `avc1.${hex(au[i + 4])}${hex(au[i + 5])}${hex(au[i + 6])}`;
    }
  }
  return null;
}

// ---- H.264 decoding + reconstruction pipeline -----------------------------------------------
// send(au) feeds VideoDecoder (reconfiguring it at a tier change), each output picture is copied
// into libdec's picture buffer and reconstructed; onMesh(frame, mesh, meta) gets the result.
class Pipeline {
  constructor(dec, info, onMesh, onError) {
    this.dec = dec;
    this.info = info;
    this.onMesh = onMesh;
    this.onError = onError;
    this.meta = new Map(); // frame -> {tier, segment, sent}
    this.chain = Promise.resolve();
    this.pending = 0; // outputs not reconstructed yet
    this.waiters = [];
    this.tier = -1;
    this.skipBefore = 0; // frames before this are decoded but not reconstructed (after a seek)
    this.throttleMs = 0;
    this.withNormals = false; // the page shades with facet normals
    this.lookahead = 3;
    this.reconstructMs = 0;
    this.copyMs = 0;
    this.frames = 0;
    this.failed = false;
    this.staging = null;
    this.makeDecoder();
  }
  makeDecoder() {
    this.vd = new VideoDecoder({
      output: (f) => this.output(f),
      error: (e) => this.fail(new Error(`H.264 decoder (WebCodecs): ${e.message}`)),
    });
    this.tier = -1;
  }
  fail(e) {
    if (this.failed) return;
    this.failed = true;
    this.onError(e);
    this.wake();
  }
  wake() { const w = this.waiters; this.waiters = []; for (const f of w) f(); }
  // Waits until cond() holds, or for 100 ms without progress (an H.264 decoder may hold pictures
  // until it gets more access units: never wait for an output that needs more input).
  async waitFor(cond) {
    while (!cond() && !this.failed) {
      let timer;
      const woke = await new Promise((r) => { this.waiters.push(() => r(true)); timer = setTimeout(() => r(false), 100); });
      clearTimeout(timer);
      if (!woke) return false;
    }
    return true;
  }
  async configure(tier, au) {
    const t = this.info.tiers[tier];
    const codec = codecFromAnnexB(au) || 'avc1.f4001f';
    const config = { codec, codedWidth: t.gridSize, codedHeight: t.gridSize,
      hardwareAcceleration: 'prefer-software', optimizeForLatency: true };
    const sup = await VideoDecoder.isConfigSupported(config);
    if (!sup.supported)
      throw new Error(`this browser cannot decode tier ${tier} (${t.gridSize}x${t.gridSize}, ${t.bitDepth}-bit 4:4:4, ${codec}) with WebCodecs`);
    if (this.vd.state === 'closed') this.makeDecoder();
    this.vd.configure(config);
    this.tier = tier;
    this.codec = codec;
  }
  async send(au) {
    if (this.failed) return;
    if (au.tier !== this.tier) {
      if (!au.isIdr) throw new Error(`tier change to ${au.tier} at frame ${au.frame} without an IDR`);
      if (this.tier >= 0) await this.flush();
      await this.configure(au.tier, au.data);
    }
    this.meta.set(au.frame, { tier: au.tier, segment: au.segment, sent: performance.now() });
    // The chunk copies the bytes: au.data (WebAssembly memory) may change after this call.
    this.vd.decode(new EncodedVideoChunk({ type: au.isIdr ? 'key' : 'delta', timestamp: au.frame, data: au.data }));
    this.pending++;
    // Stay only `lookahead` pictures ahead of the outputs (so the file is fetched as it plays);
    // when the decoder holds more pictures than that before it outputs one, the wait times out
    // and the lookahead grows to the decoder's delay.
    if (!(await this.waitFor(() => this.vd.decodeQueueSize <= 2 && this.pending <= this.lookahead))) {
      this.lookahead = Math.min(16, this.lookahead + 1);
    }
  }
  async flush() {
    if (this.tier < 0 || this.vd.state !== 'configured') return;
    try {
      await this.vd.flush();
    } catch (e) {
      if (!this.failed) throw e;
    }
    await this.chain;
  }
  reset() {
    if (this.vd.state !== 'closed') this.vd.reset();
    this.tier = -1;
    this.meta.clear();
    this.pending = 0;
    this.chain = Promise.resolve();
    this.wake();
  }
  output(f) {
    const epoch = this.vd; // frames of a decoder that was reset are dropped
    this.chain = this.chain.then(() => this.process(f, epoch)).catch((e) => this.fail(e));
  }
  async process(f, epoch) {
    const frame = f.timestamp;
    const meta = this.meta.get(frame);
    try {
      if (this.failed || epoch !== this.vd || !meta || frame < this.skipBefore) return;
      const t = this.info.tiers[meta.tier];
      const want = t.bitDepth > 8 ? 'I444P10' : 'I444';
      if (f.format !== want)
        throw new Error(`WebCodecs gave ${f.format} pictures for tier ${meta.tier}; GIV needs ${want}`);
      if (f.codedWidth < t.gridSize || f.visibleRect.width !== t.gridSize || f.visibleRect.height !== t.gridSize)
        throw new Error(`WebCodecs gave a ${f.visibleRect.width}x${f.visibleRect.height} picture for a ${t.gridSize} tier`);
      const pic = this.dec.pictureBuffer(t.gridSize, t.bitDepth);
      const c0 = performance.now();
      if (!this.staging || this.staging.length !== pic.bytes) this.staging = new Uint8Array(pic.bytes);
      // Copied into a JavaScript buffer first: WebAssembly memory may grow (detach) meanwhile.
      await f.copyTo(this.staging, { layout: pic.layout });
      if (epoch !== this.vd) return;
      this.dec.pictureView(pic).set(this.staging);
      const c1 = performance.now();
      if (this.throttleMs) while (performance.now() - c1 < this.throttleMs);
      const r0 = performance.now();
      const mesh = this.dec.reconstruct(frame, meta.tier, pic, this.withNormals);
      const r1 = performance.now();
      this.copyMs += c1 - c0;
      this.reconstructMs += r1 - r0;
      this.frames++;
      this.onMesh(frame, mesh, meta, { copyMs: c1 - c0, reconstructMs: r1 - r0, latencyMs: r1 - meta.sent });
    } finally {
      f.close();
      this.meta.delete(frame);
      this.pending = Math.max(0, this.pending - 1);
      this.wake();
    }
  }
}

// ---- whole-file modes (tests) ------------------------------------------------------------
async function fetchAll(url) {
  const r = await fetch(url, { cache: 'no-store' });
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

// Decodes every tier of a file and returns the conformance mesh MD5 of each frame.
async function conformance(url) {
  const lib = await libPromise;
  const bytes = await fetchAll(url);
  const probe = lib.createDecoder();
  probe.push(bytes);
  const info = probe.info();
  probe.destroy();
  if (!info) throw new Error(`${url}: no sequence header`);
  const tiers = [];
  for (let t = 0; t < info.tierCount; ++t) {
    const dec = lib.createDecoder();
    dec.push(bytes);
    dec.endOfInput();
    dec.selectTier(t);
    const frames = [];
    let error = null;
    const p = new Pipeline(dec, info, (frame, mesh) => {
      frames.push({ frame, mesh: meshMd5(mesh), vertices: mesh.vertexCount, triangles: mesh.triangleCount });
    }, (e) => { error = error || e; });
    for (;;) {
      const au = dec.nextAccessUnit();
      if (au.status !== Status.OK) break;
      await p.send(au);
      if (error) break;
    }
    if (!error) await p.flush().catch((e) => { error = e; });
    if (p.vd.state !== 'closed') p.vd.close();
    dec.destroy();
    if (error) throw error;
    frames.sort((a, b) => a.frame - b.frame);
    tiers.push({ tier: t, gridSize: info.tiers[t].gridSize, bitDepth: info.tiers[t].bitDepth, frames });
  }
  return { tiers };
}

// Reconstruction speed: decodes tier `tier` once, keeps every picture, then times `reps` passes
// of giv_decoder_reconstruct over them (the same pictures the native bench reconstructs).
async function benchReconstruct(url, tier, reps) {
  const lib = await libPromise;
  const bytes = await fetchAll(url);
  const dec = lib.createDecoder();
  dec.push(bytes);
  dec.endOfInput();
  const info = dec.info();
  dec.selectTier(tier);
  const t = info.tiers[tier];
  const pictures = [];
  let error = null;
  const p = new Pipeline(dec, info, (frame, mesh, meta) => {
    const pic = dec.pictureBuffer(t.gridSize, t.bitDepth);
    pictures.push({ frame, tier: meta.tier, data: dec.pictureView(pic).slice() });
  }, (e) => { error = error || e; });
  for (;;) {
    const au = dec.nextAccessUnit();
    if (au.status !== Status.OK) break;
    await p.send(au);
  }
  await p.flush();
  if (error) throw error;
  pictures.sort((a, b) => a.frame - b.frame);
  // The segment metadata of every frame must still be cached: reconstruct in a decoder that has
  // parsed the whole file (max_cached_segments = 8 by default; a larger file is cut to 8 segments).
  const pic = dec.pictureBuffer(t.gridSize, t.bitDepth);
  let vertices = 0;
  let n = 0;
  const usable = [];
  for (const q of pictures) {
    dec.pictureView(pic).set(q.data);
    try { vertices += dec.reconstruct(q.frame, q.tier, pic, false).vertexCount; usable.push(q); } catch (e) { /* evicted */ }
  }
  const t0 = performance.now();
  for (let r = 0; r < reps; ++r) {
    for (const q of usable) {
      dec.pictureView(pic).set(q.data);
      dec.reconstruct(q.frame, q.tier, pic, false);
      ++n;
    }
  }
  const ms = performance.now() - t0;
  // the picture copy into WebAssembly memory is timed separately and subtracted
  const c0 = performance.now();
  for (let r = 0; r < reps; ++r) for (const q of usable) dec.pictureView(pic).set(q.data);
  const copy = performance.now() - c0;
  dec.destroy();
  return { frames: usable.length, reps, reconstructions: n, msPerFrame: (ms - copy) / n,
    copyMsPerFrame: copy / n, vertices: vertices / Math.max(1, usable.length) };
}

// ---- streaming playback -------------------------------------------------------------------------
class Playback {
  constructor(lib, opts) {
    this.lib = lib;
    this.opts = opts;
    this.src = new RangeSource(opts.url);
    this.chunk = opts.chunk || 65536;
    this.gen = 0;
    this.unacked = 0;
    this.maxAhead = 6;
    this.tierMode = opts.tier ?? 'auto';
    this.waiters = [];
    this.blockedMs = 0;
    this.window = { start: performance.now(), frames: 0, blockedMs: 0 };
    this.measuredFps = null;
    this.events = [];
  }
  post(msg, transfer) { postMessage(msg, transfer || []); }
  wake() { const w = this.waiters; this.waiters = []; for (const f of w) f(); }
  async open() {
    const dec = this.dec = this.lib.createDecoder();
    // 1. the first bytes: file and sequence headers (and the first segment)
    const head = await this.src.read(0, this.chunk);
    this.pos = head.length;
    dec.push(head);
    let info = dec.info();
    while (!info) {
      if (this.pos >= this.src.size) { dec.endOfInput(); info = dec.info(); if (!info) throw new Error('no sequence header'); }
      const more = await this.src.read(this.pos, this.pos + this.chunk);
      this.pos += more.length;
      dec.push(more);
      info = dec.info();
    }
    // 2. the index from the end of the file (TAIL then INDX), for seeking
    this.indexError = null;
    // (from the bytes already fetched when the first request got the whole file)
    const range = (a, b) => (b <= head.length ? Promise.resolve(head.subarray(a, b)) : this.src.read(a, b));
    if (this.src.size > 20) {
      try {
        const tail = await range(this.src.size - 20, this.src.size);
        const off = this.lib.readTail(tail);
        if (off !== null && off < this.src.size) {
          dec.loadIndex(await range(off, this.src.size));
        }
      } catch (e) {
        this.indexError = e.message; // play on; seeking then uses the segments seen
      }
    }
    info = dec.info();
    this.info = info;
    if (info.frameCount === null) info.frameCount = info.knownFrameCount;
    const segments = [];
    for (let i = 0; i < info.knownSegmentCount; ++i) segments.push(dec.segment(i));
    this.segments = segments;
    this.fps = info.fpsNum / Math.max(1, info.fpsDen);
    this.byteRate = info.frameCount ? this.src.size / (info.frameCount / this.fps) : 0;
    // tier: manual, or auto (start with the largest the browser can decode; adapt at segments)
    this.tier = this.tierMode === 'auto' ? 0 : Math.min(Number(this.tierMode), info.tierCount - 1);
    dec.selectTier(this.tier);
    this.pipeline = new Pipeline(dec, info, (f, m, meta, t) => this.onMesh(f, m, meta, t), (e) => this.fatal(e));
    this.pipeline.throttleMs = this.opts.throttle || 0;
    this.post({ type: 'info', info, size: this.src.size, segments, indexError: this.indexError });
    this.loop(this.gen);
  }
  fatal(e) {
    if (this.dead) return;
    this.dead = true;
    this.post({ type: 'error', message: e instanceof GivError ? `${e.statusName}: ${e.detail}` : e.message, status: e.statusName || null });
    this.wake();
  }
  onMesh(frame, mesh, meta, t) {
    this.unacked++;
    this.window.frames++;
    const positions = mesh.positions.slice();
    // Indices are sent only when they differ from the last ones sent (frames of a segment
    // usually share their connectivity), so the page re-uploads only the positions.
    let indices = null;
    const last = this.lastIndices;
    const same = last && last.gen === this.gen && last.data.length === mesh.indices.length &&
      last.data.every((v, i) => v === mesh.indices[i]);
    if (!same) {
      indices = mesh.indices.slice();
      this.connectivity = (this.connectivity || 0) + 1;
      this.lastIndices = { gen: this.gen, data: indices.slice() };
    }
    const transfer = indices ? [positions.buffer, indices.buffer] : [positions.buffer];
    this.post({ type: 'frame', gen: this.gen, frame, tier: meta.tier, segment: meta.segment,
      vertexCount: mesh.vertexCount, triangleCount: mesh.triangleCount, positions, indices,
      connectivity: this.connectivity, timing: t, stats: this.stats() }, transfer);
  }
  stats() {
    const p = this.pipeline;
    return { bytesFetched: this.src.bytes, size: this.src.size, requests: this.src.requests,
      netBytesPerSecond: this.src.seconds > 0 ? this.src.bytes / this.src.seconds : 0,
      byteRate: this.byteRate, tier: p ? p.tier : this.tier, tierMode: this.tierMode,
      measuredFps: this.measuredFps, reconstructMs: p && p.frames ? p.reconstructMs / p.frames : 0,
      copyMs: p && p.frames ? p.copyMs / p.frames : 0, framesDecoded: p ? p.frames : 0,
      codec: p ? p.codec : null };
  }
  ack(gen) { if (gen === this.gen) { this.unacked = Math.max(0, this.unacked - 1); this.wake(); } }
  // Throughput of the last segment (frames per second of decode + reconstruct, time spent waiting
  // for the page excluded) decides the next segment's tier in auto mode.
  chooseTier(segmentIndex) {
    const now = performance.now();
    const w = this.window;
    const busy = now - w.start - w.blockedMs;
    if (w.frames < 8) return; // measure over at least 8 frames (segments may be shorter)
    if (busy > 0) this.measuredFps = (1000 * w.frames) / busy;
    this.window = { start: now, frames: 0, blockedMs: 0 };
    if (this.tierMode !== 'auto' || this.measuredFps === null) return;
    const cur = this.info.tiers[this.pipeline.tier >= 0 ? this.pipeline.tier : this.tier].gridSize;
    let best = -1;
    for (let t = 0; t < this.info.tierCount; ++t) {
      const n = this.info.tiers[t].gridSize;
      const predicted = this.measuredFps * (cur / n) * (cur / n);
      if (predicted >= 1.2 * this.fps && (best < 0 || n > this.info.tiers[best].gridSize)) best = t;
    }
    if (best < 0) { // nothing fits: the smallest tier
      best = 0;
      for (let t = 1; t < this.info.tierCount; ++t) if (this.info.tiers[t].gridSize < this.info.tiers[best].gridSize) best = t;
    }
    if (best !== this.tier) {
      this.events.push({ type: 'auto', fromTier: this.tier, toTier: best, afterSegment: segmentIndex, measuredFps: this.measuredFps });
      this.setTier(best);
    }
  }
  setTier(t) {
    this.tier = t;
    this.dec.selectTier(t); // applies from the next segment start (its IDR)
  }
  async loop(gen) {
    const dec = this.dec;
    let lastSegment = -1;
    try {
      for (;;) {
        if (gen !== this.gen || this.dead) return;
        const au = dec.nextAccessUnit();
        if (au.status === Status.NEED_MORE_DATA) {
          if (this.pos >= this.src.size) { dec.endOfInput(); continue; }
          // the next chunk was requested when this one arrived (network overlaps decoding)
          const pending = this.prefetch && this.prefetch.pos === this.pos ? this.prefetch.data
            : this.src.read(this.pos, this.pos + this.chunk);
          this.prefetch = null;
          const data = await pending;
          if (gen !== this.gen) return;
          this.pos += data.length;
          if (this.pos < this.src.size) {
            const p = { pos: this.pos, data: this.src.read(this.pos, this.pos + this.chunk) };
            p.data.catch(() => {}); // an error surfaces when the chunk is awaited
            this.prefetch = p;
          }
          dec.push(data);
          continue;
        }
        if (au.status === Status.END_OF_STREAM) {
          await this.pipeline.flush();
          if (gen === this.gen) this.post({ type: 'ended', gen, stats: this.stats() });
          return;
        }
        if (au.segment !== lastSegment) {
          lastSegment = au.segment;
          this.post({ type: 'segment', gen, segment: au.segment, frame: au.frame, tier: au.tier });
        }
        // back-pressure: the page shows frames at the frame rate; stay a few frames ahead
        if (this.unacked >= this.maxAhead) {
          const b0 = performance.now();
          while (this.unacked >= this.maxAhead && gen === this.gen && !this.dead) await new Promise((r) => this.waiters.push(r));
          this.window.blockedMs += performance.now() - b0;
          if (gen !== this.gen) return;
        }
        await this.pipeline.send(au);
        if (au.isIdr && au.frame === this.segmentFirst(au.segment)) this.chooseTier(au.segment);
      }
    } catch (e) {
      if (gen === this.gen) this.fatal(e);
    }
  }
  segmentFirst(segment) {
    const s = this.segments[segment];
    return s ? s.firstFrame : -1;
  }
  async seek(frame) {
    this.gen++;
    this.wake();
    this.pipeline.reset();
    this.unacked = 0;
    const offset = this.dec.seek(frame);
    this.dec.selectTier(this.tier);
    this.pipeline.skipBefore = frame;
    this.pos = offset;
    this.window = { start: performance.now(), frames: 0, blockedMs: 0 };
    this.post({ type: 'seeked', gen: this.gen, frame, offset });
    this.loop(this.gen);
  }
}

let playback = null;
onmessage = async (ev) => {
  const msg = ev.data;
  try {
    if (msg.type === 'open') {
      const lib = await libPromise;
      playback = new Playback(lib, msg);
      await playback.open();
    } else if (msg.type === 'ack') {
      if (playback) playback.ack(msg.gen);
    } else if (msg.type === 'seek') {
      if (playback) await playback.seek(msg.frame);
    } else if (msg.type === 'tier') {
      if (playback) {
        playback.tierMode = msg.tier;
        if (msg.tier !== 'auto') playback.setTier(Number(msg.tier));
      }
    } else if (msg.type === 'events') {
      postMessage({ type: 'events', id: msg.id, events: playback ? playback.events : [] });
    } else if (msg.type === 'conformance') {
      postMessage({ type: 'result', id: msg.id, result: await conformance(msg.url) });
    } else if (msg.type === 'bench') {
      postMessage({ type: 'result', id: msg.id, result: await benchReconstruct(msg.url, msg.tier, msg.reps) });
    }
  } catch (e) {
    const message = e instanceof GivError ? `${e.statusName}: ${e.detail}` : (e && e.message) || String(e);
    if (msg.id !== undefined) postMessage({ type: 'result', id: msg.id, error: message });
    else if (playback) playback.fatal(e);
    else postMessage({ type: 'error', message });
  }
};
