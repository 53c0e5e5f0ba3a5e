// MD5 (RFC 1321), incremental, for the conformance mesh hash computed in the page
// (conformance/README.md: u32 vertex_count, u32 triangle_count, float32 xyz..., u32 indices...,
// little-endian).
const S = [7, 12, 17, 22, 5, 9, 14, 20, 4, 11, 16, 23, 6, 10, 15, 21];
const K = new Uint32Array(64);
for (let i = 0; i < 64; ++i) K[i] = Math.floor(Math.abs(Math.sin(i + 1)) * 4294967296) >>> 0;

export class Md5 {
  constructor() {
    this.h = new Uint32Array([0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476]);
    this.block = new Uint8Array(64);
    this.used = 0;
    this.length = 0;
    this.w = new Uint32Array(16);
  }
  compress(b, off) {
    const w = this.w;
    for (let i = 0; i < 16; ++i)
      w[i] = b[off + 4 * i] | (b[off + 4 * i + 1] << 8) | (b[off + 4 * i + 2] << 16) | (b[off + 4 * i + 3] << 24);
    let [a, bb, c, d] = this.h;
    for (let i = 0; i < 64; ++i) {
      let f, g;
      if (i < 16) { f = (bb & c) | (~bb & d); g = i; }
      else if (i < 32) { f = (d & bb) | (~d & c); g = (5 * i + 1) & 15; }
      else if (i < 48) { f = bb ^ c ^ d; g = (3 * i + 5) & 15; }
      else { f = c ^ (bb | ~d); g = (7 * i) & 15; }
      const t = d;
      d = c;
      c = bb;
      const x = (a + f + K[i] + w[g]) | 0;
      const s = S[(i >> 4) * 4 + (i & 3)];
      bb = (bb + ((x << s) | (x >>> (32 - s)))) | 0;
      a = t;
    }
    this.h[0] += a; this.h[1] += bb; this.h[2] += c; this.h[3] += d;
  }
  update(bytes) {
    let i = 0;
    this.length += bytes.length;
    if (this.used) {
      while (i < bytes.length && this.used < 64) this.block[this.used++] = bytes[i++];
      if (this.used < 64) return this;
      this.compress(this.block, 0);
      this.used = 0;
    }
    for (; i + 64 <= bytes.length; i += 64) this.compress(bytes, i);
    while (i < bytes.length) this.block[this.used++] = bytes[i++];
    return this;
  }
  hex() {
    const bits = this.length * 8;
    const pad = new Uint8Array(((this.used < 56 ? 56 : 120) - this.used) + 8);
    pad[0] = 0x80;
    const n = pad.length;
    for (let k = 0; k < 8; ++k) pad[n - 8 + k] = Math.floor(bits / 2 ** (8 * k)) & 255;
    const len = this.length;
    this.update(pad);
    this.length = len;
    let s = '';
    for (const v of this.h) for (let k = 0; k < 4; ++k) s += ((v >>> (8 * k)) & 255).toString(16).padStart(2, '0');
    return s;
  }
}

export function md5Hex(bytes) { return new Md5().update(bytes).hex(); }

// The conformance mesh hash (spec/reconstruction.md rule 9) of a reconstructed mesh.
export function meshMd5(mesh) {
  const m = new Md5();
  m.update(new Uint8Array(new Uint32Array([mesh.vertexCount, mesh.triangleCount]).buffer));
  m.update(new Uint8Array(mesh.positions.buffer, mesh.positions.byteOffset, 12 * mesh.vertexCount));
  m.update(new Uint8Array(mesh.indices.buffer, mesh.indices.byteOffset, 12 * mesh.triangleCount));
  return m.hex();
}
