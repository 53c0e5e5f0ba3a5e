#include "decode_util.hpp"

namespace giv::cli {

int exit_for_dec(giv_status st) {
  switch (st) {
    case GIV_OK:
    case GIV_END_OF_STREAM:
      return kExitOk;
    case GIV_ERR_NEED_MORE_DATA:
    case GIV_ERR_TRUNCATED:
    case GIV_ERR_CORRUPT:
    case GIV_ERR_UNSUPPORTED:
    case GIV_ERR_LIMIT:
      return kExitBadStream;
    default:
      return kExitInternal;
  }
}

DecodedFile::DecodedFile(const std::string& path) : path_(path), data_(read_file(path)) {
  const giv_status st = giv_probe(data_.data(), data_.size(), &info_);
  if (st == GIV_ERR_NEED_MORE_DATA)
    fail(kExitBadStream, "'" + path + "' is truncated: it ends inside its headers");
  if (st != GIV_OK)
    fail(exit_for_dec(st),
         "'" + path + "' is not a readable GIV file (" + giv_status_name(st) + ")");
}

DecodedFile::~DecodedFile() {
  giv_avc_file_close(&file_);
}

void DecodedFile::fail_status(giv_status st, const std::string& what) const {
  const char* why = file_ ? giv_avc_file_error(file_) : giv_avc_open_error();
  fail(exit_for_dec(st), "'" + path_ + "' tier " + std::to_string(tier_) + ": " + what + ": " +
                             giv_status_name(st) + (why && *why ? std::string(": ") + why : ""));
}

void DecodedFile::open_tier(uint32_t tier) {
  giv_avc_file_close(&file_);
  tier_ = tier;
  const giv_status st = giv_avc_file_open_memory(data_.data(), data_.size(), tier, nullptr, &file_);
  if (st != GIV_OK) fail_status(st, "cannot open");
}

bool DecodedFile::next(enc::TriMesh* mesh, uint32_t* frame) {
  giv_avc_mesh m;
  const giv_status st = giv_avc_file_next(file_, &m);
  if (st == GIV_END_OF_STREAM) return false;
  if (st != GIV_OK) fail_status(st, "decoding failed");
  mesh->V.resize(m.vertex_count);
  mesh->F.resize(m.triangle_count);
  for (uint32_t i = 0; i < m.vertex_count; ++i)
    mesh->V[i] =
        Eigen::Vector3d(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
  for (uint32_t i = 0; i < m.triangle_count; ++i)
    mesh->F[i] = {int(m.indices[3 * i]), int(m.indices[3 * i + 1]), int(m.indices[3 * i + 2])};
  *frame = m.frame;
  return true;
}

uint32_t pick_tier(const giv_sequence_info& info, const Args& args, const char* option) {
  if (!args.has(option)) return 0;
  long long n = 0;
  try {
    n = parse_integer(args.str(option), 0, 65535, option);
  } catch (const Failure& f) {
    args.usage_error(f.message);
  }
  std::string sizes;
  for (uint32_t t = 0; t < info.tier_count; ++t) {
    if (info.tiers[t].grid_size == n) return t;
    sizes += (t ? ", " : "") + std::to_string(info.tiers[t].grid_size);
  }
  if (n < info.tier_count) return uint32_t(n);
  args.usage_error(std::string(option) + ": the file has no tier " + args.str(option) +
                   " (grid sizes " + sizes + "; indices 0.." + std::to_string(info.tier_count - 1) +
                   ")");
}

}  // namespace giv::cli
