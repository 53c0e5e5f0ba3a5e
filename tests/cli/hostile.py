#!/usr/bin/env python3
"""Makes hostile .giv files from good ones, for the tools' regression tests (tests/cli/hardening.sh).

Usage: hostile.py CASE OUT IN.giv [OTHER.giv]
Each case rewrites chunks of IN.giv (recomputing CRC-32C where the damage must get past the CRC)
as an attacker or a bad disk would; see CASES below.
"""
import struct
import subprocess
import sys


def _crc_table():
    t = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ (0x82F63B78 if c & 1 else 0)
        t.append(c)
    return t


_T = _crc_table()


def crc32c(data, crc=0):
    crc ^= 0xFFFFFFFF
    for b in data:
        crc = _T[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def read(path):
    data = open(path, 'rb').read()
    head, pos, out = data[:8], 8, []
    while pos + 12 <= len(data):
        tag = data[pos:pos + 4]
        n = struct.unpack_from('<I', data, pos + 4)[0]
        out.append([tag, bytearray(data[pos + 8:pos + 8 + n]), pos])
        pos += 12 + n
    return head, out


def chunk(tag, payload, crc=None):
    c = crc32c(payload, crc32c(tag)) if crc is None else crc
    return tag + struct.pack('<I', len(payload)) + bytes(payload) + struct.pack('<I', c)


def write(path, head, chunks):
    with open(path, 'wb') as f:
        f.write(head)
        for c in chunks:
            f.write(chunk(c[0], c[1], c[3] if len(c) > 3 else None))


def raw_bytes(head, chunks, bad_crc_index=None):
    out = bytearray(head)
    for i, c in enumerate(chunks):
        b = bytearray(chunk(c[0], c[1]))
        if i == bad_crc_index:
            b[-1] ^= 0xFF
        out += b
    return out


def vidus(chunks):
    return [c for c in chunks if c[0] == b'VIDU']


def zstd(data):
    return subprocess.run(['zstd', '-19', '-q', '-c'], input=data, stdout=subprocess.PIPE,
                          check=True).stdout


# ---- H.264: rewrite the picture size in a sequence parameter set ---------------------------------

class Bits:
    def __init__(self, data):
        self.data, self.pos = data, 0

    def u(self, n):
        v = 0
        for _ in range(n):
            v = v << 1 | (self.data[self.pos >> 3] >> (7 - (self.pos & 7))) & 1
            self.pos += 1
        return v

    def ue(self):
        z = 0
        while self.u(1) == 0:
            z += 1
        return (1 << z) - 1 + self.u(z)


class Writer:
    def __init__(self):
        self.bits = []

    def u(self, n, v):
        self.bits += [(v >> (n - 1 - i)) & 1 for i in range(n)]

    def ue(self, v):
        v += 1
        n = v.bit_length()
        self.u(n - 1, 0)
        self.u(n, v)

    def bytes(self):
        b = self.bits + [0] * (-len(self.bits) % 8)
        return bytes(int(''.join(map(str, b[i:i + 8])), 2) for i in range(0, len(b), 8))


def unescape(nal):
    out, zeros = bytearray(), 0
    for b in nal:
        if zeros >= 2 and b == 3:
            zeros = 0
            continue
        out.append(b)
        zeros = zeros + 1 if b == 0 else 0
    return out


def escape(rbsp):
    out, zeros = bytearray(), 0
    for b in rbsp:
        if zeros >= 2 and b <= 3:
            out.append(3)
            zeros = 0
        out.append(b)
        zeros = zeros + 1 if b == 0 else 0
    return out


def resize_sps(annexb, width_mbs, height_mbs):
    """Annex B access unit with its SPS saying width_mbs x height_mbs macroblocks."""
    starts = [i for i in range(len(annexb) - 3) if annexb[i:i + 3] == b'\x00\x00\x01']
    for k, s in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else len(annexb)
        while end > s and annexb[end - 1] == 0 and k + 1 < len(starts):
            end -= 1
        nal = annexb[s + 3:end]
        if nal[0] & 0x1F != 7:
            continue
        rbsp = unescape(nal[1:])
        r, w = Bits(rbsp), Writer()
        profile = r.u(8)
        w.u(8, profile)
        w.u(16, r.u(16))  # constraint flags, level
        w.ue(r.ue())      # sps id
        if profile in (100, 110, 122, 244, 44, 83, 86, 118, 128, 138, 139, 134, 135):
            cf = r.ue()
            w.ue(cf)
            if cf == 3:
                w.u(1, r.u(1))
            w.ue(r.ue())
            w.ue(r.ue())
            w.u(1, r.u(1))
            scaling = r.u(1)
            assert scaling == 0, 'scaling lists not handled'
            w.u(1, 0)
        w.ue(r.ue())  # log2_max_frame_num_minus4
        poc = r.ue()
        w.ue(poc)
        assert poc in (0, 2), 'pic_order_cnt_type 1 not handled'
        if poc == 0:
            w.ue(r.ue())
        w.ue(r.ue())      # max_num_ref_frames
        w.u(1, r.u(1))    # gaps
        r.ue()
        r.ue()
        w.ue(width_mbs - 1)
        w.ue(height_mbs - 1)
        frame_mbs_only = r.u(1)
        w.u(1, frame_mbs_only)
        if not frame_mbs_only:
            w.u(1, r.u(1))
        w.u(1, r.u(1))  # direct_8x8_inference
        crop = r.u(1)   # the crop of the old size does not apply: none
        if crop:
            for _ in range(4):
                r.ue()
        w.u(1, 0)
        while r.pos < len(rbsp) * 8:  # VUI and the stop bit, as they were
            w.u(1, r.u(1))
        bits = w.bits
        while bits and bits[-1] == 0:
            bits.pop()
        w.bits = bits
        new = bytes([nal[0]]) + bytes(escape(w.bytes()))
        return annexb[:s + 3] + new + annexb[end:]
    raise SystemExit('no SPS in the access unit')


# ---- cases ------------------------------------------------------------------------------------------

def case_seqh8(head, chunks, other):
    """A SEQH of 8 tiers, a tier-7 access unit, then the real SEQH (the verify heap overflow)."""
    seqh = chunks[0][1]
    tiers = seqh[12]
    big = bytearray(seqh[:12]) + bytes([8]) + seqh[13:16] + seqh[16:24] * 8
    au = bytearray(vidus(chunks)[0][1])
    au[0] = 7
    return head, [[b'SEQH', big], [b'VIDU', au]] + chunks, None


def case_layt_bomb(head, chunks, other):
    """The first LAYT claims 16 MiB of zeros (a zstd frame of a few hundred bytes)."""
    raw = 16 << 20
    for c in chunks:
        if c[0] == b'LAYT':
            c[1] = bytearray(c[1][:4]) + struct.pack('<I', raw) + zstd(bytes(raw))
            break
    return head, chunks, None


def case_frec_bomb(head, chunks, other):
    """Every FREC claims 64 MiB (above libdec's max_metadata_size)."""
    frame = zstd(bytes(1 << 20))
    for c in chunks:
        if c[0] == b'FREC':
            c[1] = struct.pack('<I', 64 << 20) + frame
    return head, chunks, None


def case_index_entry(head, chunks, other):
    """An INDX entry that names the wrong byte (CRC recomputed): the index disagrees with the file."""
    for c in chunks:
        if c[0] == b'INDX':
            g = struct.unpack_from('<I', c[1], 0)[0]
            at = 8 + 16 * g + 4 * 1  # segment 0, tier 0, second access unit
            e = struct.unpack_from('<I', c[1], at)[0]
            struct.pack_into('<I', c[1], at, e + 4)
    return head, chunks, None


def case_segment_index(head, chunks, other):
    """The second SEGM says segment_index 7 (CRC recomputed): libdec rejects the file."""
    segs = [c for c in chunks if c[0] == b'SEGM']
    struct.pack_into('<I', segs[1][1], 0, 7)
    return head, chunks, None


def case_flip_tier0(head, chunks, other):
    """A flipped byte (CRC not fixed) in tier 0's second access unit of segment 1."""
    segs = [i for i, c in enumerate(chunks) if c[0] == b'SEGM']
    units = [c for c in chunks[segs[1]:] if c[0] == b'VIDU' and c[1][0] == 0]
    c = units[1]
    c.append(crc32c(c[1], crc32c(c[0])))
    c[1][len(c[1]) // 2] ^= 0x40
    return head, chunks, None


def case_flip_index(head, chunks, other):
    """A flipped byte (CRC not fixed) inside the INDX chunk."""
    for c in chunks:
        if c[0] == b'INDX':
            c.append(crc32c(c[1], crc32c(c[0])))
            c[1][20] ^= 0x01
    return head, chunks, None


def case_swap_pictures(head, chunks, other):
    """The H.264 of OTHER (another grid size or bit depth), CRCs recomputed: the pictures do not
    fit the tier."""
    _, ochunks = read(other)
    mine, theirs = vidus(chunks), vidus(ochunks)
    for a, b in zip(mine, theirs):
        a[1] = bytearray(a[1][:8]) + b[1][8:]
    return head, chunks, None


def case_huge_sps(head, chunks, other):
    """The first access unit's SPS says 16240 x 16240 (CRC recomputed)."""
    c = vidus(chunks)[0]
    c[1] = bytearray(c[1][:8]) + resize_sps(bytes(c[1][8:]), 1015, 1015)
    # The chunk grew: drop the index (a file without one is valid, as a live recording).
    return head, [c for c in chunks if c[0] not in (b'INDX', b'TAIL')], None


def case_far_tail(head, chunks, other):
    """TAIL points 2^40 bytes on (CRC recomputed): a reader must check it against the file."""
    chunks[-1][1] = bytearray(struct.pack('<Q', 1 << 40))
    return head, chunks, None


CASES = {k[5:]: v for k, v in globals().items() if k.startswith('case_')}


def main():
    if len(sys.argv) < 4 or sys.argv[1] not in CASES:
        sys.exit('usage: hostile.py {%s} OUT IN.giv [OTHER.giv]' % ','.join(CASES))
    head, chunks = read(sys.argv[3])
    head, chunks, _ = CASES[sys.argv[1]](head, chunks, sys.argv[4] if len(sys.argv) > 4 else None)
    write(sys.argv[2], head, chunks)


if __name__ == '__main__':
    main()
