// Fuzz target: the parsing paths of `giv info` and `giv verify` (tools/giv_file.cpp and
// tools/decode_util.cpp: libdec through its C API, one decoder per tier, index loaded first,
// H.264 through the libavcodec adapter with the picture size bounded, recovery after damage).
// Input: file bytes. The tools must report a problem for any file: no crash, no unbounded
// allocation, no exception other than their own Failure.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "decode_util.hpp"
#include "giv_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace giv::cli;
  const std::string path = "/tmp/giv_fuzz_tools_" + std::to_string(::getpid()) + ".giv";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const GivFile g = scan_giv(path);  // giv info
    if (g.have_sequence && g.info.tier_count > 0 && g.info.tier_count <= GIV_MAX_TIERS) {
      // giv verify / decode: every tier decoded, with recovery.
      GivInput in(path);
      std::vector<uint8_t> head;
      const giv_sequence_info info = probe_input(&in, &head);
      std::vector<std::unique_ptr<TierDecoder>> decs;
      std::vector<TierDecoder*> ptrs;
      uint64_t from = 0;
      giv::enc::TriMesh mesh;
      for (uint32_t t = 0; t < info.tier_count; ++t) {
        decs.push_back(std::make_unique<TierDecoder>("tier", t, true, true));
        decs.back()->on_mesh = [&mesh](uint32_t, const giv_avc_mesh& m) { to_trimesh(m, &mesh); };
        if (!decs.back()->start(head.data(), head.size())) continue;
        from = decs.back()->seek(0);
        ptrs.push_back(decs.back().get());
      }
      feed_all(&in, ptrs, from);
    }
  } catch (const Failure&) {
  }
  std::remove(path.c_str());
  return 0;
}
