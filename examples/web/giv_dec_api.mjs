// libdec in WebAssembly: a JavaScript mirror of the C API of libdec/include/giv/giv_dec.h.
// giv_dec.mjs + giv_dec.wasm are libdec's own sources built by emscripten (examples/web/
// CMakeLists.txt); giv_wasm.c flattens the C structs into uint32 words read here.
//
//   const lib = await GivLib.load();
//   const dec = lib.createDecoder();
//   dec.push(bytes);                       // any piece of the file, in order
//   const info = dec.info();               // throws GivError NEED_MORE_DATA until the header is in
//   const au = dec.nextAccessUnit();       // {status, data, frame, segment, tier, isIdr, offset}
//   const mesh = dec.reconstruct(frame, picture);   // typed-array views into WebAssembly memory
//
// Status codes are libdec's (giv_status). Views returned (au.data, mesh.positions...) point into
// WebAssembly memory: valid until the next call on the decoder, as in the C API.
import createGivDec from './giv_dec.mjs';

export const Status = Object.freeze({
  OK: 0,
  INVALID_ARG: -1,
  NEED_MORE_DATA: -2,
  TRUNCATED: -3,
  CORRUPT: -4,
  UNSUPPORTED: -5,
  LIMIT: -6,
  OUT_OF_MEMORY: -7,
  INTERNAL: -8,
  END_OF_STREAM: 1,
});

export class GivError extends Error {
  constructor(status, name, message) {
    super(`${name}: ${message}`);
    this.status = status;
    this.statusName = name;
    this.detail = message;
  }
}

export class GivLib {
  static async load(options = {}) {
    const m = await createGivDec(options);
    return new GivLib(m);
  }
  constructor(m) {
    this.m = m;
    this.scratch = m._gw_malloc(64 * 4); // uint32 out-parameters of every call
  }
  u32() { return new Uint32Array(this.m.HEAPU8.buffer, this.scratch, 64); }
  heap() { return this.m.HEAPU8; }
  statusName(st) { return this.m.UTF8ToString(this.m._gw_status_name(st)); }
  malloc(n) {
    const p = this.m._gw_malloc(n);
    if (!p) throw new GivError(Status.OUT_OF_MEMORY, 'GIV_ERR_OUT_OF_MEMORY', `cannot allocate ${n} bytes`);
    return p;
  }
  free(p) { this.m._gw_free(p); }
  createDecoder() { return new GivDecoder(this); }
  // giv_read_tail on the file's last bytes: the INDX offset, or null when there is no index.
  readTail(bytes) {
    const p = this.malloc(bytes.length);
    this.heap().set(bytes, p);
    const st = this.m._gw_read_tail(p, bytes.length, this.scratch);
    this.free(p);
    if (st !== Status.OK) throw new GivError(st, this.statusName(st), 'TAIL chunk unreadable');
    const o = this.u32();
    if (o[0] === 0xffffffff && o[1] === 0xffffffff) return null;
    return o[1] * 4294967296 + o[0];
  }
}

export class GivDecoder {
  constructor(lib) {
    this.lib = lib;
    this.m = lib.m;
    this.dec = this.m._gw_create();
    if (!this.dec) throw new GivError(Status.OUT_OF_MEMORY, 'GIV_ERR_OUT_OF_MEMORY', 'cannot create a decoder');
    this.inBuf = 0;
    this.inCap = 0;
    this.pic = null;
    this.mesh = null;
  }
  destroy() {
    if (this.dec) this.m._gw_destroy(this.dec);
    for (const p of [this.inBuf, this.pic && this.pic.ptr, this.mesh && this.mesh.pos,
      this.mesh && this.mesh.idx, this.mesh && this.mesh.nrm]) if (p) this.lib.free(p);
    this.dec = 0;
  }
  lastError() { return this.m.UTF8ToString(this.m._gw_last_error(this.dec)); }
  check(st, what) {
    if (st === Status.OK || st === Status.END_OF_STREAM || st === Status.NEED_MORE_DATA) return st;
    throw new GivError(st, this.lib.statusName(st), this.lastError() || what);
  }
  // Bytes of the file in order, in pieces of any size (giv_decoder_push; the decoder copies them).
  push(bytes) {
    if (bytes.length > this.inCap) {
      if (this.inBuf) this.lib.free(this.inBuf);
      this.inCap = Math.max(bytes.length, 65536);
      this.inBuf = this.lib.malloc(this.inCap);
    }
    this.lib.heap().set(bytes, this.inBuf);
    return this.check(this.m._gw_push(this.dec, this.inBuf, bytes.length), 'push');
  }
  endOfInput() { return this.check(this.m._gw_end_of_input(this.dec), 'end of input'); }
  // giv_decoder_get_info; null while the sequence header is incomplete (NEED_MORE_DATA).
  info() {
    const st = this.check(this.m._gw_get_info(this.dec, this.lib.scratch), 'get_info');
    if (st !== Status.OK) return null;
    const o = this.lib.u32();
    const tiers = [];
    for (let t = 0; t < o[2]; ++t)
      tiers.push({ gridSize: o[10 + 4 * t], bitDepth: o[11 + 4 * t], profileIdc: o[12 + 4 * t],
        chromaFormat: o[13 + 4 * t] });
    return { versionMajor: o[0], versionMinor: o[1], tierCount: o[2], quantMode: o[3],
      fpsNum: o[4], fpsDen: o[5], frameCount: o[6] === 0xffffffff ? null : o[6],
      knownSegmentCount: o[7], knownFrameCount: o[8], indexLoaded: !!o[9], tiers };
  }
  segment(i) {
    this.check(this.m._gw_get_segment(this.dec, i, this.lib.scratch), 'get_segment');
    const o = this.lib.u32();
    return { offset: o[1] * 4294967296 + o[0], firstFrame: o[2], frameCount: o[3] };
  }
  selectTier(t) { return this.check(this.m._gw_select_tier(this.dec, t), 'select_tier'); }
  // {status: OK, data (view, valid until the next call), frame, segment, offset, tier, isIdr} or
  // {status: NEED_MORE_DATA} / {status: END_OF_STREAM}; errors throw GivError.
  nextAccessUnit() {
    const st = this.check(this.m._gw_next_access_unit(this.dec, this.lib.scratch), 'next_access_unit');
    if (st !== Status.OK) return { status: st };
    const o = this.lib.u32();
    return { status: st, data: new Uint8Array(this.m.HEAPU8.buffer, o[0], o[1]), frame: o[2],
      segment: o[3], offset: o[5] * 4294967296 + o[4], tier: o[6], isIdr: !!o[7] };
  }
  loadIndex(bytes) {
    const p = this.lib.malloc(bytes.length);
    this.lib.heap().set(bytes, p);
    const st = this.m._gw_load_index(this.dec, p, bytes.length);
    this.lib.free(p);
    return this.check(st, 'load_index');
  }
  // giv_decoder_seek: the byte offset to push from.
  seek(frame) {
    this.check(this.m._gw_seek(this.dec, frame, this.lib.scratch), 'seek');
    const o = this.lib.u32();
    return o[1] * 4294967296 + o[0];
  }
  meshCapacity(tier) {
    this.check(this.m._gw_mesh_capacity(this.dec, tier, this.lib.scratch), 'mesh_capacity');
    const o = this.lib.u32();
    return { maxVertices: o[0], maxTriangles: o[1] };
  }
  // A picture buffer in WebAssembly memory for an N x N 4:4:4 picture: planes back to back,
  // row stride N samples. Returns {ptr, bytes, layout} for VideoFrame.copyTo(view, {layout}).
  pictureBuffer(n, bitDepth) {
    const bps = bitDepth > 8 ? 2 : 1;
    const plane = n * n * bps;
    if (!this.pic || this.pic.n !== n || this.pic.bps !== bps) {
      if (this.pic) this.lib.free(this.pic.ptr);
      this.pic = { n, bps, bitDepth, ptr: this.lib.malloc(3 * plane), bytes: 3 * plane,
        layout: [0, 1, 2].map((c) => ({ offset: c * plane, stride: n * bps })) };
    }
    this.pic.bitDepth = bitDepth;
    return this.pic;
  }
  pictureView(pic) { return new Uint8Array(this.m.HEAPU8.buffer, pic.ptr, pic.bytes); }
  // giv_decoder_reconstruct of frame from pic (pictureBuffer). Mesh buffers are allocated once
  // per capacity in WebAssembly memory; the result views point into them (no copy).
  reconstruct(frame, tier, pic, withNormals = false) {
    const cap = this.meshCapacity(tier);
    let mb = this.mesh;
    if (!mb || mb.maxV < cap.maxVertices || mb.maxT < cap.maxTriangles || (withNormals && !mb.nrm)) {
      if (mb) for (const p of [mb.pos, mb.idx, mb.nrm]) if (p) this.lib.free(p);
      mb = this.mesh = { maxV: cap.maxVertices, maxT: cap.maxTriangles,
        pos: this.lib.malloc(12 * cap.maxVertices), idx: this.lib.malloc(12 * cap.maxTriangles),
        nrm: withNormals ? this.lib.malloc(12 * cap.maxVertices) : 0 };
    }
    const io = this.lib.u32();
    const plane = pic.n * pic.n * pic.bps;
    io[0] = pic.ptr; io[1] = pic.ptr + plane; io[2] = pic.ptr + 2 * plane;
    io[3] = io[4] = io[5] = pic.n * pic.bps;
    io[6] = io[7] = pic.n; io[8] = pic.bitDepth;
    io[9] = mb.pos; io[10] = mb.maxV; io[11] = mb.idx; io[12] = mb.maxT;
    io[13] = withNormals ? mb.nrm : 0;
    this.check(this.m._gw_reconstruct(this.dec, frame, this.lib.scratch), `reconstruct frame ${frame}`);
    const o = this.lib.u32();
    const nv = o[14], nt = o[15], buf = this.m.HEAPU8.buffer;
    return { vertexCount: nv, triangleCount: nt,
      positions: new Float32Array(buf, mb.pos, 3 * nv),
      indices: new Uint32Array(buf, mb.idx, 3 * nt),
      normals: withNormals ? new Float32Array(buf, mb.nrm, 3 * nv) : null };
  }
}
