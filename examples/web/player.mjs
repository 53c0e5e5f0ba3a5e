// The GIV web player's page: UI, playback clock and WebGL2 drawing. The worker (worker.mjs) does
// the fetching, libdec parsing, WebCodecs decoding and reconstruction and posts meshes here.
// URL parameters: src (the .giv URL), tier (auto | index), fast=1 (draw every frame as soon as it
// is reconstructed: measures the pipeline's frame rate), chunk (range request size in bytes),
// throttle (ms of extra work per frame in the worker: exercises the automatic tier choice),
// paused=1 (start paused), nodraw=1 (skip WebGL: measures fetch + decode + reconstruct alone).
const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);
const canvas = $('view');

// ---- small matrix helpers (column-major 4x4) ---------------------------------------------------
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
}
function lookAt(eye, target, up) {
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const l = Math.hypot(...a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const z = norm(sub(eye, target)), x = norm(cross(up, z)), y = cross(z, x);
  return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1];
}
function mul(a, b) {
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[4 * c + r] += a[4 * k + r] * b[4 * c + k];
  return o;
}

// ---- WebGL2 renderer -------------------------------------------------------------------------
const BACKGROUND = [0.125, 0.141, 0.157];
class Renderer {
  constructor(cv) {
    const gl = this.gl = cv.getContext('webgl2', { antialias: false });
    if (!gl) throw new Error('WebGL2 is not available in this browser');
    const vs = `#version 300 es
      layout(location=0) in vec3 p;
      uniform mat4 mvp; out vec3 wp;
      void main() { wp = p; gl_Position = mvp * vec4(p, 1.0); }`;
    const fs = `#version 300 es
      precision highp float; in vec3 wp; uniform vec3 eyeDir; out vec4 color;
      // facet normal from the screen-space derivatives: no normal buffer to upload per frame
      void main() { float l = abs(dot(normalize(cross(dFdx(wp), dFdy(wp))), eyeDir));
        color = vec4(vec3(0.85, 0.78, 0.66) * (0.3 + 0.7 * l), 1.0); }`;
    const sh = (type, src) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    };
    const prog = this.prog = gl.createProgram();
    gl.attachShader(prog, sh(gl.VERTEX_SHADER, vs));
    gl.attachShader(prog, sh(gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(prog);
    if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
    this.uMvp = gl.getUniformLocation(prog, 'mvp');
    this.uEye = gl.getUniformLocation(prog, 'eyeDir');
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    this.pos = gl.createBuffer();
    this.idx = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, this.pos);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.idx);
    gl.enable(gl.DEPTH_TEST);
    this.count = 0;
    // orbit camera, set from the first frame's bounds
    this.yaw = 0; this.pitch = 0.15; this.zoom = 1;
    this.center = null;
  }
  setMesh(m) {
    const gl = this.gl;
    gl.bindVertexArray(this.vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.pos);
    gl.bufferData(gl.ARRAY_BUFFER, m.positions, gl.DYNAMIC_DRAW);
    // the worker sends indices only when the connectivity changed (a new segment or layout)
    if (m.indices) {
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, m.indices, gl.DYNAMIC_DRAW);
      this.count = 3 * m.triangleCount;
      this.connectivity = m.connectivity;
    } else if (this.connectivity !== m.connectivity) {
      throw new Error(`frame ${m.frame}: connectivity ${m.connectivity} was never received`);
    }
    if (!this.center) this.frameCamera(m.positions);
  }
  // Centre, size and up axis (the longest extent: performers stand) from the first frame.
  frameCamera(p) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; i += 3) for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], p[i + k]); hi[k] = Math.max(hi[k], p[i + k]); }
    this.center = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
    this.radius = Math.max(1e-6, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    const ext = [0, 1, 2].map((k) => hi[k] - lo[k]);
    this.upAxis = params.get('up') ? 'xyz'.indexOf(params.get('up')) : ext.indexOf(Math.max(...ext));
  }
  matrices() {
    const w = canvas.width, h = canvas.height;
    const up = [0, 0, 0]; up[this.upAxis] = 1;
    const a = (this.upAxis + 1) % 3, b = (this.upAxis + 2) % 3; // horizontal axes
    const d = 2.6 * this.radius / this.zoom;
    const dir = [0, 0, 0];
    dir[b] = Math.cos(this.pitch) * Math.cos(this.yaw);
    dir[a] = Math.cos(this.pitch) * Math.sin(this.yaw);
    dir[this.upAxis] = Math.sin(this.pitch);
    const eye = this.center.map((c, k) => c + d * dir[k]);
    const proj = perspective(Math.PI / 4, w / h, d / 20, d * 3);
    return { mvp: mul(proj, lookAt(eye, this.center, up)), eyeDir: dir, width: w, height: h };
  }
  draw() {
    const gl = this.gl;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(...BACKGROUND, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!this.count || !this.center) return;
    const m = this.matrices();
    gl.useProgram(this.prog);
    gl.uniformMatrix4fv(this.uMvp, false, m.mvp);
    gl.uniform3fv(this.uEye, m.eyeDir);
    gl.bindVertexArray(this.vao);
    gl.drawElements(gl.TRIANGLES, this.count, gl.UNSIGNED_INT, 0);
  }
  // 1 where a pixel differs from the background (rows top to bottom). Draws first: the drawing
  // buffer is not preserved after it is shown.
  readMask() {
    this.draw();
    const gl = this.gl, w = canvas.width, h = canvas.height;
    const px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const bg = BACKGROUND.map((c) => Math.round(c * 255));
    const mask = new Uint8Array(w * h);
    for (let y = 0; y < h; ++y) for (let x = 0; x < w; ++x) {
      const i = 4 * ((h - 1 - y) * w + x);
      mask[y * w + x] = Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 12 ? 1 : 0;
    }
    return { width: w, height: h, mask };
  }
}

// ---- the player ---------------------------------------------------------------------------------
class Player {
  constructor() {
    this.renderer = new Renderer(canvas);
    this.worker = new Worker(new URL('./worker.mjs', import.meta.url), { type: 'module' });
    this.worker.onmessage = (e) => this.onMessage(e.data);
    this.worker.onerror = (e) => this.showError(`worker: ${e.message || 'failed to start'}`);
    this.fast = params.get('fast') === '1';
    this.noDraw = params.get('nodraw') === '1'; // measurement: the pipeline without WebGL
    this.playing = params.get('paused') !== '1';
    this.needPoster = true;
    this.queue = [];
    this.gen = 0;
    this.info = null;
    this.current = null;
    this.error = null;
    this.workerEnded = false;
    this.log = []; // drawn frames: {frame, tier, segment, vertexCount, t}
    this.segmentsSeen = [];
    this.firstFrame = null; // {t, bytesFetched, size}
    this.stats = {};
    this.clock = null; // {t0, frame0}
    this.stalls = 0;
    this.requests = new Map();
    this.nextId = 1;
    this.drawTimes = [];
    this.bindUi();
    requestAnimationFrame((t) => this.tick(t));
    setInterval(() => this.showStats(), 250);
  }
  open(url) {
    this.src = url;
    this.worker.postMessage({ type: 'open', url: new URL(url, location.href).href,
      tier: params.get('tier') || 'auto', chunk: Number(params.get('chunk')) || 65536,
      throttle: Number(params.get('throttle')) || 0 });
  }
  request(msg) { // worker call with a reply (tests)
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.requests.set(id, { resolve, reject });
      this.worker.postMessage({ ...msg, id });
    });
  }
  showError(message) {
    this.error = message;
    const el = $('error');
    el.textContent = `Cannot play ${this.src || 'the file'}: ${message}`;
    el.style.display = 'block';
  }
  onMessage(m) {
    if (m.type === 'result') {
      const r = this.requests.get(m.id);
      this.requests.delete(m.id);
      if (r) m.error ? r.reject(new Error(m.error)) : r.resolve(m.result ?? m.events);
    } else if (m.type === 'events') {
      const r = this.requests.get(m.id);
      this.requests.delete(m.id);
      if (r) r.resolve(m.events);
    } else if (m.type === 'info') {
      this.info = m.info;
      this.size = m.size;
      this.segments = m.segments;
      $('seek').max = String(Math.max(0, m.info.frameCount - 1));
      const sel = $('tier');
      m.info.tiers.forEach((t, i) => {
        const o = document.createElement('option');
        o.value = String(i);
        o.textContent = `${t.gridSize}² ${t.bitDepth}-bit`;
        sel.appendChild(o);
      });
      sel.value = params.get('tier') || 'auto';
    } else if (m.type === 'frame') {
      if (m.gen !== this.gen) return;
      this.stats = m.stats;
      m.recv = performance.now();
      this.queue.push(m);
      if (this.fast && this.playing) this.present();
      else if (!this.playing && this.needPoster) this.showPoster();
    } else if (m.type === 'segment') {
      if (m.gen === this.gen) this.segmentsSeen.push({ segment: m.segment, frame: m.frame, tier: m.tier });
    } else if (m.type === 'seeked') {
      this.gen = m.gen;
    } else if (m.type === 'ended') {
      if (m.gen !== this.gen) return;
      this.stats = m.stats;
      this.workerEnded = true;
    } else if (m.type === 'error') {
      this.showError(m.message);
    }
  }
  // Draws the next frame due (fast mode: every frame in order) and acknowledges it.
  present(now = performance.now()) {
    let shown = null;
    if (this.fast) {
      shown = this.queue.shift();
    } else {
      if (!this.queue.length) return;
      if (!this.clock) this.clock = { t0: now, frame0: this.queue[0].frame };
      const due = this.clock.frame0 + ((now - this.clock.t0) / 1000) * this.fps();
      if (this.queue[0].frame > due) return;
      // Every frame is shown (no audio to keep in sync): a late frame moves the clock instead
      shown = this.queue.shift();
      this.ack();
      if (due - shown.frame > 2) { this.stalls++; this.clock = { t0: now, frame0: shown.frame }; }
    }
    if (!shown) return;
    if (this.fast) this.ack();
    this.needPoster = false;
    this.current = shown;
    const d0 = performance.now();
    if (!this.noDraw) {
      this.renderer.setMesh(shown);
      this.renderer.draw();
    }
    const t = performance.now();
    this.drawMs = (this.drawMs || 0) * 0.9 + 0.1 * (t - d0);
    this.drawTimes.push(t);
    if (!this.firstFrame) this.firstFrame = { t, bytesFetched: shown.stats.bytesFetched, size: shown.stats.size };
    this.log.push({ frame: shown.frame, tier: shown.tier, segment: shown.segment, vertexCount: shown.vertexCount, t, timing: shown.timing, recv: shown.recv, drawMs: t - d0 });
    $('seek').value = String(shown.frame);
  }
  // Paused after opening or seeking: show the first frame there (a poster), then wait.
  showPoster() {
    const m = this.queue.shift();
    this.needPoster = false;
    this.ack();
    this.current = m;
    this.renderer.setMesh(m);
    this.renderer.draw();
    if (!this.firstFrame) this.firstFrame = { t: performance.now(), bytesFetched: m.stats.bytesFetched, size: m.stats.size };
    this.log.push({ frame: m.frame, tier: m.tier, segment: m.segment, vertexCount: m.vertexCount, t: performance.now(), poster: true });
    $('seek').value = String(m.frame);
  }
  // The stream ended and every frame was shown.
  get ended() { return this.workerEnded && this.queue.length === 0; }
  ack() { this.worker.postMessage({ type: 'ack', gen: this.gen }); }
  fps() { return this.info ? this.info.fpsNum / Math.max(1, this.info.fpsDen) : 30; }
  tick(now) {
    const drawn = this.drawTimes.length;
    if (this.playing && !this.fast) this.present(now);
    if (this.renderer.dirty && drawn === this.drawTimes.length) this.renderer.draw();
    this.renderer.dirty = false;
    requestAnimationFrame((t) => this.tick(t));
  }
  play() { this.playing = true; this.clock = null; $('play').textContent = 'Pause'; if (this.fast) while (this.queue.length) this.present(); }
  pause() { this.playing = false; $('play').textContent = 'Play'; }
  seek(frame) {
    this.queue = [];
    this.clock = null;
    this.workerEnded = false;
    this.gen = -1; // frames of the old position are dropped until 'seeked'
    this.needPoster = true;
    this.worker.postMessage({ type: 'seek', frame });
  }
  setTier(t) { this.worker.postMessage({ type: 'tier', tier: String(t) }); }
  displayedFps() {
    const d = this.drawTimes;
    let k = d.length - 1;
    const now = performance.now();
    while (k > 0 && now - d[k - 1] < 1000) --k;
    return d.length - k > 1 ? (1000 * (d.length - 1 - k)) / Math.max(1, d[d.length - 1] - d[k]) : 0;
  }
  showStats() {
    const s = this.stats, c = this.current, i = this.info;
    if (!i) return;
    const t = c ? i.tiers[c.tier] : null;
    $('time').textContent = `${c ? c.frame : 0} / ${i.frameCount}`;
    $('stats').textContent = [
      `tier      ${t ? `${c.tier}: ${t.gridSize}x${t.gridSize} ${t.bitDepth}-bit` : '-'}  (${s.tierMode === 'auto' ? 'auto' : 'manual'}${s.measuredFps ? `, measured ${s.measuredFps.toFixed(0)} frames/s` : ''})`,
      `frame     ${c ? c.frame : '-'} / ${i.frameCount} at ${this.fps().toFixed(2)} fps, segment ${c ? c.segment : '-'}`,
      `mesh      ${c ? `${c.vertexCount} vertices, ${c.triangleCount} triangles` : '-'}`,
      `shown     ${this.displayedFps().toFixed(1)} frames/s, stalls ${this.stalls}, draw ${(this.drawMs || 0).toFixed(1)} ms`,
      `decoded   ${s.framesDecoded || 0} frames (${s.codec || ''}), reconstruct ${(s.reconstructMs || 0).toFixed(2)} ms, picture copy ${(s.copyMs || 0).toFixed(2)} ms`,
      `network   fetched ${((s.bytesFetched || 0) / 1024).toFixed(0)} KB of a ${((s.size || 0) / 1024).toFixed(0)} KB file in ${s.requests || 0} range requests, ${((s.netBytesPerSecond || 0) / 1024).toFixed(0)} KB/s (file needs ${((s.byteRate || 0) / 1024).toFixed(0)} KB/s)`,
    ].join('\n');
  }
  bindUi() {
    $('play').textContent = this.playing ? 'Pause' : 'Play';
    $('play').onclick = () => (this.playing ? this.pause() : this.play());
    $('seek').onchange = (e) => this.seek(Number(e.target.value));
    $('tier').onchange = (e) => this.setTier(e.target.value);
    window.addEventListener('keydown', (e) => { if (e.code === 'Space') { e.preventDefault(); $('play').click(); } });
    // orbit controls: drag to turn, wheel to zoom
    let drag = null;
    canvas.addEventListener('pointerdown', (e) => { drag = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener('pointerup', () => { drag = null; });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const r = this.renderer;
      r.yaw -= (e.clientX - drag.x) * 0.01;
      r.pitch = Math.max(-1.5, Math.min(1.5, r.pitch + (e.clientY - drag.y) * 0.01));
      drag = { x: e.clientX, y: e.clientY };
      r.dirty = true;
    });
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      const r = this.renderer;
      r.zoom = Math.max(0.2, Math.min(10, r.zoom * Math.exp(-e.deltaY * 0.001)));
      r.dirty = true;
    }, { passive: false });
    $('open').onsubmit = (e) => { e.preventDefault(); location.search = `?src=${encodeURIComponent($('url').value)}`; };
  }
}

let player;
try {
  player = new Player();
  window.givPlayer = player; // for tests and the console
  if (typeof VideoDecoder === 'undefined') player.showError('this browser has no WebCodecs VideoDecoder');
  else if (params.get('src')) player.open(params.get('src'));
  else $('open').style.display = 'block';
} catch (e) {
  $('error').textContent = `Cannot start the player: ${e.message}`;
  $('error').style.display = 'block';
  window.givPlayer = { error: e.message };
}
