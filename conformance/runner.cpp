// giv_conformance: checks a decoder against the conformance vectors and the must_reject files,
// naming the layer that failed (container, metadata, video, mesh).
//   giv_conformance --vectors DIR [--decoder CMD]   every DIR/<id>/{stream.giv,test.json}
//     [--picture-layout L]   with --decoder: compare only tiers of picture layout L (skip others)
//   giv_conformance --must-reject DIR               DIR/expected.json + DIR/<id>.giv
//   giv_conformance --emit FILE                     prints this decoder's hashes (protocol below)
//   giv_conformance --self-test                     MD5 against RFC 1321's test suite
// Built-in decoder: libdec (container, metadata, reconstruction) + giv_dec_avcodec (H.264).
// --decoder CMD runs `CMD <stream.giv>` for each vector; it must print, for every tier and frame,
//   plane <tier> <frame> <c> <md5>     (c = 0, 1, 2; samples row-major, 8-bit: 1 byte, 10-bit:
//                                       u16 little-endian; luma tiles: c = 0 the whole 3P x P
//                                       luma plane, 1 and 2 the 4:2:0 chroma planes)
//   mesh <tier> <frame> <md5> <vertices> <triangles>   (spec/reconstruction.md rule 9)
// and the runner compares those lines (video and mesh layers) with test.json.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "format.h"
#include "giv/giv_dec.h"
#include "giv_dec_avcodec.h"
#include "json.h"
#include "md5.h"
#include "zstd_decoder.h"

namespace fs = std::filesystem;
using giv::conf::Json;
using giv::conf::Md5;

namespace {

std::vector<uint8_t> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool load_json(const fs::path& p, Json* j) {
  const auto b = read_file(p);
  const std::string s(b.begin(), b.end());
  return giv::conf::JsonParser(s).parse(j);
}

// One decoded frame of one tier, as hashes.
struct FrameHashes {
  std::string planes[3], mesh;
  uint32_t vertices = 0, triangles = 0;
};
struct TierResult {
  std::string error;  // first failure (layer-prefixed)
  giv_status status = GIV_OK;  // libdec's status of that failure (GIV_OK: none, or not libdec's)
  uint32_t access_units = 0;
  std::string container_md5;
  std::map<uint32_t, FrameHashes> frames;
};

// Plane c as decoded; chroma of a 4:2:0 picture (luma tiles) is half the size each way.
std::string plane_md5(const giv_picture& p, uint32_t c, bool c420) {
  Md5 m;
  const uint32_t w = c420 && c ? (p.width + 1) / 2 : p.width;
  const uint32_t h = c420 && c ? (p.height + 1) / 2 : p.height;
  for (uint32_t y = 0; y < h; ++y) {
    const uint8_t* row = static_cast<const uint8_t*>(p.planes[c]) + y * p.stride_bytes[c];
    for (uint32_t x = 0; x < w; ++x) {
      if (p.bit_depth > 8) {
        const uint16_t v = reinterpret_cast<const uint16_t*>(row)[x];
        const uint8_t b[2] = {uint8_t(v), uint8_t(v >> 8)};
        m.update(b, 2);
      } else {
        m.update(row + x, 1);
      }
    }
  }
  return m.hex();
}

std::string mesh_md5(const std::vector<float>& pos, const std::vector<uint32_t>& idx,
                     uint32_t nv, uint32_t nt) {
  Md5 m;
  m.update_u32(nv);
  m.update_u32(nt);
  for (uint32_t i = 0; i < 3 * nv; ++i) {
    uint32_t b;
    std::memcpy(&b, &pos[i], 4);
    m.update_u32(b);
  }
  for (uint32_t i = 0; i < 3 * nt; ++i) m.update_u32(idx[i]);
  return m.hex();
}

// Decodes one tier with libdec + the adapter.
TierResult decode_tier(const std::vector<uint8_t>& file, uint32_t tier) {
  TierResult r;
  giv_decoder* dec = nullptr;
  giv_avc_decoder* avc = nullptr;
  if (giv_decoder_create(nullptr, &dec) != GIV_OK || giv_avc_create(1, &avc) != GIV_OK) {
    r.error = "internal: cannot create decoders";
    return r;
  }
  giv_status st = giv_decoder_push(dec, file.data(), file.size(), nullptr);
  if (st == GIV_OK) st = giv_decoder_end_of_input(dec);
  giv_sequence_info info;
  if (st == GIV_OK) st = giv_decoder_get_info(dec, &info);
  if (st == GIV_OK) st = giv_decoder_select_tier(dec, tier);
  uint32_t maxv = 0, maxt = 0;
  if (st == GIV_OK) st = giv_decoder_mesh_capacity(dec, tier, &maxv, &maxt);
  if (st != GIV_OK) {
    r.error = std::string("container: ") + giv_status_name(st) + " " + giv_decoder_last_error(dec);
    giv_avc_destroy(&avc);
    giv_decoder_destroy(&dec);
    return r;
  }
  std::vector<float> pos(size_t(maxv) * 3);
  std::vector<uint32_t> idx(size_t(maxt) * 3);
  Md5 container;
  auto receive = [&]() {
    giv_picture pic;
    uint32_t frame;
    giv_status s;
    while ((s = giv_avc_receive(avc, &pic, &frame)) == GIV_OK) {
      FrameHashes& fh = r.frames[frame];
      const bool c420 = info.tiers[tier].chroma_format == 1;
      for (uint32_t c = 0; c < 3; ++c) fh.planes[c] = plane_md5(pic, c, c420);
      giv_mesh mesh = {pos.data(), maxv, idx.data(), maxt, nullptr, 0, 0};
      const giv_status rs = giv_decoder_reconstruct(dec, frame, &pic, &mesh);
 if (rs != GIV_OK) {
        if (r.status == GIV_OK) r.status = rs;
        if (r.error.empty())
          r.error = "mesh: frame " + std::to_string(frame) + ": " + giv_status_name(rs) + " " +
                    giv_decoder_last_error(dec);
        continue;
      }
      fh.vertices = mesh.vertex_count;
      fh.triangles = mesh.triangle_count;
      fh.mesh = mesh_md5(pos, idx, mesh.vertex_count, mesh.triangle_count);
    }
    if (s != GIV_ERR_NEED_MORE_DATA && s != GIV_END_OF_STREAM && r.error.empty())
      r.error = std::string("video: ") + giv_status_name(s);
  };
  for (;;) {
    giv_access_unit au;
    st = giv_decoder_next_access_unit(dec, &au);
    if (st == GIV_END_OF_STREAM) break;
    if (st != GIV_OK) {
      r.error = std::string("container: ") + giv_status_name(st) + " " + giv_decoder_last_error(dec);
      break;
    }
    ++r.access_units;
    container.update_u32(au.frame);
    container.update_u32(uint32_t(au.size));
    container.update(au.data, au.size);
    if (giv_avc_send(avc, au.data, au.size, au.frame) != GIV_OK && r.error.empty())
      r.error = "video: libavcodec rejected access unit of frame " + std::to_string(au.frame);
    receive();
  }
  if (giv_avc_flush(avc) == GIV_OK) receive();
  r.container_md5 = container.hex();
  giv_avc_destroy(&avc);
  giv_decoder_destroy(&dec);
  return r;
}

// Metadata layer: every LAYT / FREC body as libdec's zstd decoder decompresses it.
std::string check_metadata(const std::vector<uint8_t>& f, const Json& expected) {
  std::vector<std::string> layouts, records;
  size_t o = giv::fmt::kFileHeaderSize;
  while (o + giv::fmt::kChunkOverhead <= f.size()) {
    uint32_t tag, size;
    std::memcpy(&tag, &f[o], 4);
    std::memcpy(&size, &f[o + 4], 4);
    if (size > f.size() - o - giv::fmt::kChunkOverhead) return "metadata: chunk overruns the file";
    const uint8_t* p = &f[o + 8];
    const size_t skip = tag == giv::fmt::kTagLayout ? 8 : tag == giv::fmt::kTagFrameRecords ? 4 : 0;
    if (skip && size >= skip) {
      uint32_t raw_size;
      std::memcpy(&raw_size, p + skip - 4, 4);
      std::vector<uint8_t> raw;
      std::string msg;
      if (giv::dec::zstd_decompress(p + skip, size - skip, raw_size, &raw, &msg) != GIV_OK)
        return "metadata: zstd: " + msg;
      (tag == giv::fmt::kTagLayout ? layouts : records).push_back(Md5::of(raw.data(), raw.size()));
    }
    o += giv::fmt::kChunkOverhead + size;
  }
  const Json& el = expected["layouts"];
  const Json& er = expected["frame_records"];
  if (el.size() != layouts.size() || er.size() != records.size())
    return "metadata: " + std::to_string(layouts.size()) + " LAYT / " +
           std::to_string(records.size()) + " FREC, expected " + std::to_string(el.size()) +
           " / " + std::to_string(er.size());
  for (size_t i = 0; i < layouts.size(); ++i)
    if (el[i].str != layouts[i]) return "metadata: LAYT " + std::to_string(i) + " body differs";
  for (size_t i = 0; i < records.size(); ++i)
    if (er[i].str != records[i]) return "metadata: FREC " + std::to_string(i) + " body differs";
  return "";
}

// Results of an external decoder: tier -> frame -> hashes.
bool run_external(const std::string& cmd, const fs::path& stream,
                  std::map<uint32_t, TierResult>* out) {
  const std::string full = cmd + " '" + stream.string() + "'";
  FILE* p = popen(full.c_str(), "r");
  if (!p) return false;
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    std::istringstream in(line);
    std::string kind;
    uint32_t tier, frame;
    in >> kind >> tier >> frame;
    FrameHashes& fh = (*out)[tier].frames[frame];
    if (kind == "plane") {
      uint32_t c;
      in >> c;
      if (c < 3) in >> fh.planes[c];
    } else if (kind == "mesh") {
      in >> fh.mesh >> fh.vertices >> fh.triangles;
    }
  }
  return pclose(p) == 0;
}

// Compares one tier's frames with test.json; returns "" or the first layer that failed.
std::string compare_frames(const Json& jt, const TierResult& r) {
  const Json& frames = jt["frames"];
  if (r.frames.size() != frames.size())
    return "video: " + std::to_string(r.frames.size()) + " frames decoded, expected " +
           std::to_string(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const Json& jf = frames[i];
    const uint32_t f = uint32_t(jf["frame"].u64());
    auto it = r.frames.find(f);
    if (it == r.frames.end()) return "video: frame " + std::to_string(f) + " missing";
    for (int c = 0; c < 3; ++c)
      if (it->second.planes[c] != jf["planes"][size_t(c)].str)
        return "video: frame " + std::to_string(f) + " plane " + std::to_string(c) + " md5 " +
               it->second.planes[c] + ", expected " + jf["planes"][size_t(c)].str;
    if (it->second.mesh != jf["mesh"].str)
      return "mesh: frame " + std::to_string(f) + " md5 " + it->second.mesh + " (" +
             std::to_string(it->second.vertices) + " v, " + std::to_string(it->second.triangles) +
             " t), expected " + jf["mesh"].str + " (" + std::to_string(jf["vertices"].u64()) +
             " v, " + std::to_string(jf["triangles"].u64()) + " t)";
  }
  return "";
}

// picture_layout >= 0 (with decoder_cmd): only tiers of that picture layout are compared (a
// decoder of one profile, e.g. OpenH264 for luma tiles); vectors without one are skipped.
int run_vectors(const fs::path& dir, const std::string& decoder_cmd, int picture_layout) {
  std::vector<fs::path> ids;
  for (const auto& e : fs::directory_iterator(dir))
    if (fs::exists(e.path() / "test.json")) ids.push_back(e.path());
  std::sort(ids.begin(), ids.end());
  int failed = 0, checked = 0;
  for (const fs::path& v : ids) {
    Json t;
    std::string err;
    const auto file = read_file(v / "stream.giv");
    giv_sequence_info info{};
    if (picture_layout >= 0) {
      bool any = giv_probe(file.data(), file.size(), &info) == GIV_OK;
      bool has = false;
      for (uint32_t ti = 0; any && ti < info.tier_count; ++ti)
        has |= info.tiers[ti].picture_layout == picture_layout;
      if (!has) {
        std::printf("SKIP %-22s no tier of picture layout %d\n", v.filename().string().c_str(),
                    picture_layout);
        continue;
      }
    }
    ++checked;
    if (!load_json(v / "test.json", &t)) err = "descriptor: test.json does not parse";
    else if (Md5::of(file.data(), file.size()) != t["stream_md5"].str)
      err = "descriptor: stream.giv does not match stream_md5";
    if (err.empty()) err = check_metadata(file, t["metadata"]);
    std::map<uint32_t, TierResult> external;
    if (err.empty() && !decoder_cmd.empty() && !run_external(decoder_cmd, v / "stream.giv", &external))
      err = "decoder command failed";
    for (size_t ti = 0; err.empty() && ti < t["tiers"].size(); ++ti) {
      const Json& jt = t["tiers"][ti];
      if (!decoder_cmd.empty()) {
        if (picture_layout >= 0 && info.tiers[ti].picture_layout != picture_layout) continue;
        err = compare_frames(jt, external[uint32_t(ti)]);
        if (!err.empty()) err = "tier " + std::to_string(ti) + ": " + err;
        continue;
      }
      const TierResult r = decode_tier(file, uint32_t(ti));
      if (r.error.rfind("container", 0) == 0) err = r.error;
      else if (r.access_units != jt["access_units"].u64() || r.container_md5 != jt["container_md5"].str)
        err = "container: tier " + std::to_string(ti) + ": " + std::to_string(r.access_units) +
              " access units, md5 " + r.container_md5 + "; expected " +
              std::to_string(jt["access_units"].u64()) + ", " + jt["container_md5"].str;
      else if (!r.error.empty()) err = r.error;
      else err = compare_frames(jt, r);
      if (!err.empty()) err = "tier " + std::to_string(ti) + ": " + err;
    }
    std::printf("%s %-22s %s\n", err.empty() ? "PASS" : "FAIL", v.filename().string().c_str(),
                err.c_str());
    failed += !err.empty();
  }
  std::printf("%d vectors, %d failed\n", checked, failed);
  return failed || checked == 0 ? 1 : 0;
}

// Full decode as a player does it; the first status that is neither OK nor END_OF_STREAM.
giv_status decode_status(const std::vector<uint8_t>& file, std::string* msg) {
  giv_decoder* dec = nullptr;
  if (giv_decoder_create(nullptr, &dec) != GIV_OK) return GIV_ERR_INTERNAL;
  giv_status st = giv_decoder_push(dec, file.data(), file.size(), nullptr);
  if (st == GIV_OK) st = giv_decoder_end_of_input(dec);
  giv_sequence_info info;
  if (st == GIV_OK) st = giv_decoder_get_info(dec, &info);
  while (st == GIV_OK) {
    giv_access_unit au;
    st = giv_decoder_next_access_unit(dec, &au);
  }
  *msg = giv_decoder_last_error(dec);
  giv_decoder_destroy(&dec);
  return st == GIV_END_OF_STREAM ? GIV_OK : st;
}

int run_must_reject(const fs::path& dir) {
  Json e;
  if (!load_json(dir / "expected.json", &e)) {
    std::printf("FAIL expected.json does not parse\n");
    return 1;
  }
  int failed = 0;
  const Json& cases = e["cases"];
  for (size_t i = 0; i < cases.size(); ++i) {
    const Json& c = cases[i];
    const fs::path f = dir / (c["id"].str + ".giv");
    std::string msg;
    giv_status st = fs::exists(f) ? decode_status(read_file(f), &msg) : GIV_ERR_INTERNAL;
    if (st == GIV_OK && c["layer"].str == "video") {
      // Found when the decoded pictures are handed to the reconstruction (e.g. a wrong size).
      const auto file = read_file(f);
      giv_sequence_info info;
      if (giv_probe(file.data(), file.size(), &info) != GIV_OK) info.tier_count = 0;
      for (uint32_t t = 0; st == GIV_OK && t < info.tier_count; ++t) {
        const TierResult r = decode_tier(file, t);
        st = r.status;
        msg = r.error;
      }
    }
    const bool ok = c["status"].str == giv_status_name(st);
    std::printf("%s %-32s expected %-20s got %-20s %s\n", ok ? "PASS" : "FAIL", c["id"].str.c_str(),
                c["status"].str.c_str(), giv_status_name(st), msg.c_str());
    failed += !ok;
  }
  std::printf("%zu must_reject cases, %d failed\n", cases.size(), failed);
  return failed || cases.size() == 0 ? 1 : 0;
}

int emit(const fs::path& stream) {
  const auto file = read_file(stream);
  giv_sequence_info info;
  if (giv_probe(file.data(), file.size(), &info) != GIV_OK) return 1;
  int rc = 0;
  for (uint32_t t = 0; t < info.tier_count; ++t) {
    const TierResult r = decode_tier(file, t);
    if (!r.error.empty()) {
      std::fprintf(stderr, "tier %u: %s\n", t, r.error.c_str());
      rc = 1;
    }
    for (const auto& [f, h] : r.frames) {
      for (int c = 0; c < 3; ++c) std::printf("plane %u %u %d %s\n", t, f, c, h.planes[c].c_str());
      std::printf("mesh %u %u %s %u %u\n", t, f, h.mesh.c_str(), h.vertices, h.triangles);
    }
  }
  return rc;
}

int self_test() {
  const char* in[] = {"", "a", "abc", "message digest", "abcdefghijklmnopqrstuvwxyz",
                      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789",
                      "1234567890123456789012345678901234567890123456789012345678901234567890"
                      "1234567890"};
  const char* want[] = {"d41d8cd98f00b204e9800998ecf8427e", "0cc175b9c0f1b6a831c399e269772661",
                        "900150983cd24fb0d6963f7d28e17f72", "f96b697d7cb7938d525a2f31aaf161d0",
                        "c3fcd3d76192e4007dfb496cca67e13b", "d174ab98d277d9f5a5611c2c9f419d9f",
                        "57edf4a22be3c955ac49da2e2107b67a"};
  int bad = 0;
  for (int i = 0; i < 7; ++i) {
    const std::string got = Md5::of(in[i], std::strlen(in[i]));
    if (got != want[i]) std::printf("FAIL md5(\"%s\") = %s\n", in[i], got.c_str()), ++bad;
  }
  // Streaming in odd pieces gives the same digest.
  std::string big(100000, 'x');
  for (size_t i = 0; i < big.size(); ++i) big[i] = char(i * 31 + 7);
  Md5 m;
  for (size_t o = 0; o < big.size(); o += 61) m.update(big.data() + o, std::min<size_t>(61, big.size() - o));
  if (m.hex() != Md5::of(big.data(), big.size())) std::printf("FAIL md5 streaming\n"), ++bad;
  std::printf("md5 self-test: %s\n", bad ? "FAIL" : "PASS");
  return bad ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string vectors, rejects, decoder, emit_file;
  int picture_layout = -1;
  bool self = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--vectors") vectors = next();
    else if (a == "--must-reject") rejects = next();
    else if (a == "--decoder") decoder = next();
    else if (a == "--emit") emit_file = next();
    else if (a == "--picture-layout") picture_layout = std::atoi(next().c_str());
    else if (a == "--self-test") self = true;
    else {
      std::fprintf(stderr, "usage: giv_conformance [--vectors DIR [--decoder CMD "
                           "[--picture-layout L]]] "
                           "[--must-reject DIR] [--emit FILE] [--self-test]\n");
      return 2;
    }
  }
  int rc = 0;
  if (self) rc |= self_test();
  if (!emit_file.empty()) rc |= emit(emit_file);
  if (!vectors.empty()) rc |= run_vectors(vectors, decoder, picture_layout);
  if (!rejects.empty()) rc |= run_must_reject(rejects);
  return rc;
}
