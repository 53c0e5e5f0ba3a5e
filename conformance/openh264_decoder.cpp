// giv_openh264_decode: an external decoder for giv_conformance --decoder (protocol in runner.cpp)
// whose H.264 decoder is Cisco's OpenH264 instead of libavcodec: libdec parses the file and
// rebuilds the meshes, OpenH264 decodes the access units of every luma-tiles tier (High profile
// 4:2:0, spec/video.md). OpenH264 has no 4:4:4 support, so 4:4:4 tiers are left out (the runner
// is told which tiers to compare with --picture-layout 1). This is what a hardware or platform
// decoder sees: the same planes as libavcodec, hence the same meshes.
//   giv_openh264_decode STREAM.giv     prints plane/mesh lines for each luma-tiles tier
#include <wels/codec_api.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "giv/giv_dec.h"
#include "md5.h"

namespace {

using giv::conf::Md5;

struct Plane {
  const uint8_t* data;
  int stride, width, height;
};

std::string plane_md5(const Plane& p) {
  Md5 m;
  for (int y = 0; y < p.height; ++y) m.update(p.data + size_t(y) * p.stride, size_t(p.width));
  return m.hex();
}

std::string mesh_md5(const std::vector<float>& pos, const std::vector<uint32_t>& idx, uint32_t nv,
                     uint32_t nt) {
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

// Decodes one tier; prints its lines. Returns false (with a message on stderr) on any failure.
bool decode_tier(const std::vector<uint8_t>& file, uint32_t tier) {
  giv_decoder* dec = nullptr;
  if (giv_decoder_create(nullptr, &dec) != GIV_OK) return false;
  giv_status st = giv_decoder_push(dec, file.data(), file.size(), nullptr);
  if (st == GIV_OK) st = giv_decoder_end_of_input(dec);
  if (st == GIV_OK) st = giv_decoder_select_tier(dec, tier);
  uint32_t maxv = 0, maxt = 0;
  if (st == GIV_OK) st = giv_decoder_mesh_capacity(dec, tier, &maxv, &maxt);
  ISVCDecoder* h264 = nullptr;
  if (st != GIV_OK || WelsCreateDecoder(&h264) != 0 || !h264) {
    std::fprintf(stderr, "tier %u: %s %s\n", tier, giv_status_name(st),
                 giv_decoder_last_error(dec));
    giv_decoder_destroy(&dec);
    return false;
  }
  int quiet = WELS_LOG_QUIET;
  h264->SetOption(DECODER_OPTION_TRACE_LEVEL, &quiet);
  SDecodingParam param;
  std::memset(&param, 0, sizeof param);
  param.eEcActiveIdc = ERROR_CON_DISABLE;  // a damaged stream must fail, not be concealed
  param.sVideoProperty.eVideoBsType = VIDEO_BITSTREAM_AVC;
  bool ok = h264->Initialize(&param) == 0;
  std::vector<float> pos(size_t(maxv) * 3);
  std::vector<uint32_t> idx(size_t(maxt) * 3);
  auto output = [&](unsigned char* const* dst, const SBufferInfo& info) {
    if (info.iBufferStatus != 1) return;
    const SSysMEMBuffer& b = info.UsrData.sSystemBuffer;
    const uint32_t frame = uint32_t(info.uiOutYuvTimeStamp);
    const Plane planes[3] = {{dst[0], b.iStride[0], b.iWidth, b.iHeight},
                             {dst[1], b.iStride[1], (b.iWidth + 1) / 2, (b.iHeight + 1) / 2},
                             {dst[2], b.iStride[1], (b.iWidth + 1) / 2, (b.iHeight + 1) / 2}};
    for (int c = 0; c < 3; ++c)
      std::printf("plane %u %u %d %s\n", tier, frame, c, plane_md5(planes[c]).c_str());
    giv_picture pic;
    std::memset(&pic, 0, sizeof pic);
    pic.planes[0] = dst[0];  // luma tiles: libdec reads the luma plane only
    pic.stride_bytes[0] = size_t(b.iStride[0]);
    pic.width = uint32_t(b.iWidth);
    pic.height = uint32_t(b.iHeight);
    pic.bit_depth = 8;
    giv_mesh mesh = {pos.data(), maxv, idx.data(), maxt, nullptr, 0, 0};
    const giv_status rs = giv_decoder_reconstruct(dec, frame, &pic, &mesh);
    if (rs != GIV_OK) {
      std::fprintf(stderr, "tier %u frame %u: %s %s\n", tier, frame, giv_status_name(rs),
                   giv_decoder_last_error(dec));
      ok = false;
      return;
    }
    std::printf("mesh %u %u %s %u %u\n", tier, frame,
                mesh_md5(pos, idx, mesh.vertex_count, mesh.triangle_count).c_str(),
                mesh.vertex_count, mesh.triangle_count);
  };
  while (ok) {
    giv_access_unit au;
    st = giv_decoder_next_access_unit(dec, &au);
    if (st == GIV_END_OF_STREAM) break;
    if (st != GIV_OK) {
      std::fprintf(stderr, "tier %u: %s %s\n", tier, giv_status_name(st),
                   giv_decoder_last_error(dec));
      ok = false;
      break;
    }
    unsigned char* dst[3] = {nullptr, nullptr, nullptr};
    SBufferInfo info;
    std::memset(&info, 0, sizeof info);
    info.uiInBsTimeStamp = au.frame;  // carried to the picture (output in presentation order)
    const DECODING_STATE ds = h264->DecodeFrameNoDelay(au.data, int(au.size), dst, &info);
    if (ds != dsErrorFree) {
      std::fprintf(stderr, "tier %u: OpenH264 error 0x%x on the access unit of frame %u\n", tier,
                   unsigned(ds), au.frame);
      ok = false;
      break;
    }
    output(dst, info);
  }
  for (int remaining = 1; ok && remaining > 0;) {  // pictures held for reordering
    remaining = 0;
    h264->GetOption(DECODER_OPTION_NUM_OF_FRAMES_REMAINING_IN_BUFFER, &remaining);
    if (remaining <= 0) break;
    unsigned char* dst[3] = {nullptr, nullptr, nullptr};
    SBufferInfo info;
    std::memset(&info, 0, sizeof info);
    if (h264->FlushFrame(dst, &info) != dsErrorFree)
      ok = false;
    else if (info.iBufferStatus != 1)
      break;
    else
      output(dst, info);
  }
  h264->Uninitialize();
  WelsDestroyDecoder(h264);
  giv_decoder_destroy(&dec);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: giv_openh264_decode STREAM.giv\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  giv_sequence_info info;
  if (!in.good() && !in.eof()) return 3;
  if (giv_probe(file.data(), file.size(), &info) != GIV_OK) {
    std::fprintf(stderr, "%s: not a GIV file\n", argv[1]);
    return 3;
  }
  bool ok = true;
  for (uint32_t t = 0; t < info.tier_count; ++t)
    if (info.tiers[t].picture_layout == GIV_PICTURE_LUMA_TILES) ok &= decode_tier(file, t);
  return ok ? 0 : 1;
}
