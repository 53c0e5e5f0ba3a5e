// Reads the binary little-endian PLY files `giv decode` writes (float x y z; uchar-count int
// vertex_indices) into {positions: Float32Array, indices: Uint32Array}.
import fs from 'node:fs';

export function readPly(file) {
  const buf = fs.readFileSync(file);
  const end = buf.indexOf('end_header\n');
  if (end < 0) throw new Error(`${file}: no PLY header`);
  const header = buf.subarray(0, end).toString('latin1');
  const nv = Number(/element vertex (\d+)/.exec(header)[1]);
  const nf = Number(/element face (\d+)/.exec(header)[1]);
  const props = header.split('\n').filter((l) => l.startsWith('property'));
  const vertexProps = props.indexOf(props.find((l) => l.startsWith('property list')));
  let o = end + 11;
  const positions = new Float32Array(3 * nv);
  for (let i = 0; i < nv; ++i) {
    for (let k = 0; k < 3; ++k) positions[3 * i + k] = buf.readFloatLE(o + 4 * k);
    o += 4 * vertexProps;
  }
  const indices = new Uint32Array(3 * nf);
  for (let t = 0; t < nf; ++t) {
    if (buf[o] !== 3) throw new Error(`${file}: face ${t} is not a triangle`);
    for (let k = 0; k < 3; ++k) indices[3 * t + k] = buf.readInt32LE(o + 1 + 4 * k);
    o += 13;
  }
  return { positions, indices };
}

// Silhouette of a mesh under a column-major 4x4 matrix, rasterised into a width x height mask
// (rows top to bottom), as the reference for the player's rendering.
export function silhouette(mesh, mvp, width, height) {
  const mask = new Uint8Array(width * height);
  const n = mesh.positions.length / 3;
  const sx = new Float64Array(n), sy = new Float64Array(n), ok = new Uint8Array(n);
  for (let i = 0; i < n; ++i) {
    const x = mesh.positions[3 * i], y = mesh.positions[3 * i + 1], z = mesh.positions[3 * i + 2];
    const cx = mvp[0] * x + mvp[4] * y + mvp[8] * z + mvp[12];
    const cy = mvp[1] * x + mvp[5] * y + mvp[9] * z + mvp[13];
    const cw = mvp[3] * x + mvp[7] * y + mvp[11] * z + mvp[15];
    ok[i] = cw > 1e-9 ? 1 : 0;
    sx[i] = ((cx / cw) * 0.5 + 0.5) * width;
    sy[i] = (1 - ((cy / cw) * 0.5 + 0.5)) * height;
  }
  const idx = mesh.indices;
  for (let t = 0; t < idx.length; t += 3) {
    const a = idx[t], b = idx[t + 1], c = idx[t + 2];
    if (!ok[a] || !ok[b] || !ok[c]) continue;
    const x0 = Math.max(0, Math.floor(Math.min(sx[a], sx[b], sx[c])));
    const x1 = Math.min(width - 1, Math.ceil(Math.max(sx[a], sx[b], sx[c])));
    const y0 = Math.max(0, Math.floor(Math.min(sy[a], sy[b], sy[c])));
    const y1 = Math.min(height - 1, Math.ceil(Math.max(sy[a], sy[b], sy[c])));
    const area = (sx[b] - sx[a]) * (sy[c] - sy[a]) - (sx[c] - sx[a]) * (sy[b] - sy[a]);
    if (area === 0) continue;
    for (let y = y0; y <= y1; ++y) for (let x = x0; x <= x1; ++x) {
      const px = x + 0.5, py = y + 0.5;
      const w0 = ((sx[b] - px) * (sy[c] - py) - (sx[c] - px) * (sy[b] - py)) / area;
      const w1 = ((sx[c] - px) * (sy[a] - py) - (sx[a] - px) * (sy[c] - py)) / area;
      if (w0 >= 0 && w1 >= 0 && w0 + w1 <= 1) mask[y * width + x] = 1;
    }
  }
  return mask;
}
