// giv_dec_avcodec convenience layer: a whole .giv file in, reconstructed meshes out.
// Drives libdec (container, metadata, reconstruction) and the giv_avc_* H.264 decoder.
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include "giv_dec_avcodec.h"

// ---- giv_avc_file -------------------------------------------------------------------------------

struct giv_avc_file {
  std::vector<uint8_t> bytes;
  size_t pos = 0;
  bool end_of_input = false;
  bool stream_ended = false;  // libdec returned GIV_END_OF_STREAM; the H.264 decoder is draining
  bool done = false;
  giv_decoder* dec = nullptr;
  giv_avc_decoder* avc = nullptr;
  uint32_t tier = 0;
  uint32_t max_v = 0, max_t = 0;
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::string error;

  ~giv_avc_file() {
    giv_avc_destroy(&avc);
    giv_decoder_destroy(&dec);
  }

  // Gives libdec the next piece of the file (bounded: it takes at most one chunk at a time).
  giv_status feed() {
    if (pos >= bytes.size()) {
      if (end_of_input) return GIV_ERR_TRUNCATED;
      end_of_input = true;
      return giv_decoder_end_of_input(dec);
    }
    size_t consumed = 0;
    const size_t n = bytes.size() - pos < (1u << 20) ? bytes.size() - pos : (1u << 20);
    const giv_status s = giv_decoder_push(dec, bytes.data() + pos, n, &consumed);
    pos += consumed;
    if (s == GIV_OK && consumed == 0) return GIV_ERR_INTERNAL;  // would spin: libdec took nothing
    return s;
  }

  giv_status fail(giv_status s, const std::string& what) {
    error = what;
    const char* e = dec ? giv_decoder_last_error(dec) : "";
    if (e && *e) error += std::string(": ") + e;
    error += std::string(" (") + giv_status_name(s) + ")";
    return s;
  }
};

namespace {

thread_local std::string g_open_error;

giv_status open_impl(std::vector<uint8_t> bytes, uint32_t tier, const giv_settings* settings,
                     giv_avc_file** out) {
  auto* f = new (std::nothrow) giv_avc_file();
  if (!f) return GIV_ERR_OUT_OF_MEMORY;
  f->bytes = std::move(bytes);
  f->tier = tier;
  giv_status s = giv_decoder_create(settings, &f->dec);
  if (s == GIV_OK) s = giv_avc_create(1, &f->avc);
  giv_sequence_info info;
  while (s == GIV_OK) {
    const giv_status i = giv_decoder_get_info(f->dec, &info);
    if (i == GIV_OK) break;
    if (i != GIV_ERR_NEED_MORE_DATA) {
      s = i;
      break;
    }
    s = f->feed();
  }
  if (s == GIV_OK) s = giv_decoder_select_tier(f->dec, tier);
  if (s == GIV_OK) s = giv_decoder_mesh_capacity(f->dec, tier, &f->max_v, &f->max_t);
  if (s == GIV_OK && tier < info.tier_count)
    s = giv_avc_set_picture_size(f->avc, info.tiers[tier].grid_size, info.tiers[tier].grid_size);
  if (s == GIV_OK) {
    try {
      f->positions.resize(size_t(f->max_v) * 3);
      f->indices.resize(size_t(f->max_t) * 3);
    } catch (const std::bad_alloc&) {
      s = GIV_ERR_OUT_OF_MEMORY;
    }
  }
  if (s != GIV_OK) {
    f->fail(s, "open");
    g_open_error = f->error;
    delete f;
    return s;
  }
  g_open_error.clear();
  *out = f;
  return GIV_OK;
}

}  // namespace

extern "C" {

giv_status giv_avc_file_open_memory(const uint8_t* data, size_t size, uint32_t tier,
                                    const giv_settings* settings, giv_avc_file** out) {
  if (!out) return GIV_ERR_INVALID_ARG;
  *out = nullptr;
  if (!data && size) return GIV_ERR_INVALID_ARG;
  try {
    return open_impl(std::vector<uint8_t>(data, data + size), tier, settings, out);
  } catch (...) {
    return GIV_ERR_OUT_OF_MEMORY;
  }
}

giv_status giv_avc_file_open_path(const char* path, uint32_t tier, const giv_settings* settings,
                                  giv_avc_file** out) {
  if (!out || !path) return GIV_ERR_INVALID_ARG;
  *out = nullptr;
  try {
    FILE* fp = std::fopen(path, "rb");
    if (!fp) {
      g_open_error = std::string(path) + ": cannot be opened";
      return GIV_ERR_INVALID_ARG;
    }
    std::vector<uint8_t> bytes;
    uint8_t buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, fp)) > 0) bytes.insert(bytes.end(), buf, buf + n);
    const bool err = std::ferror(fp) != 0;
    std::fclose(fp);
    if (err) {
      g_open_error = std::string(path) + ": read error";
      return GIV_ERR_INVALID_ARG;
    }
    const giv_status s = open_impl(std::move(bytes), tier, settings, out);
    if (s != GIV_OK) g_open_error = std::string(path) + ": " + g_open_error;
    return s;
  } catch (...) {
    return GIV_ERR_OUT_OF_MEMORY;
  }
}

const char* giv_avc_open_error(void) {
  return g_open_error.c_str();
}

void giv_avc_file_close(giv_avc_file** file) {
  if (!file || !*file) return;
  delete *file;
  *file = nullptr;
}

giv_status giv_avc_file_info(giv_avc_file* f, giv_sequence_info* info) {
  if (!f || !info) return GIV_ERR_INVALID_ARG;
  return giv_decoder_get_info(f->dec, info);
}

giv_status giv_avc_file_next(giv_avc_file* f, giv_avc_mesh* mesh) {
  if (!f || !mesh) return GIV_ERR_INVALID_ARG;
  if (f->done) return GIV_END_OF_STREAM;
  try {
    for (;;) {
      giv_picture pic;
      uint32_t frame = 0;
      giv_status s = giv_avc_receive(f->avc, &pic, &frame);
      if (s == GIV_OK) {
        giv_mesh m = {f->positions.data(), f->max_v, f->indices.data(), f->max_t, nullptr, 0, 0};
        s = giv_decoder_reconstruct(f->dec, frame, &pic, &m);
        if (s != GIV_OK) return f->fail(s, "reconstruct frame " + std::to_string(frame));
        mesh->frame = frame;
        mesh->positions = f->positions.data();
        mesh->vertex_count = m.vertex_count;
        mesh->indices = f->indices.data();
        mesh->triangle_count = m.triangle_count;
        return GIV_OK;
      }
      if (s == GIV_END_OF_STREAM) {
        f->done = true;
        return GIV_END_OF_STREAM;
      }
      if (s != GIV_ERR_NEED_MORE_DATA) return f->fail(s, "h264 decode");
      if (f->stream_ended) return f->fail(GIV_ERR_INTERNAL, "h264 decoder stalled");
      // The H.264 decoder wants input: the next access unit of the tier.
      giv_access_unit au;
      for (;;) {
        s = giv_decoder_next_access_unit(f->dec, &au);
        if (s != GIV_ERR_NEED_MORE_DATA) break;
        const giv_status p = f->feed();
        if (p != GIV_OK) return f->fail(p, "read");
      }
      if (s == GIV_END_OF_STREAM) {
        f->stream_ended = true;
        s = giv_avc_flush(f->avc);
        if (s != GIV_OK) return f->fail(s, "h264 flush");
        continue;
      }
      if (s != GIV_OK) return f->fail(s, "next access unit");
      s = giv_avc_send(f->avc, au.data, au.size, au.frame);
      if (s != GIV_OK) return f->fail(s, "h264 decode of frame " + std::to_string(au.frame));
    }
  } catch (...) {
    return f->fail(GIV_ERR_OUT_OF_MEMORY, "next");
  }
}

const char* giv_avc_file_error(const giv_avc_file* f) {
  return f ? f->error.c_str() : "";
}

}  // extern "C"
