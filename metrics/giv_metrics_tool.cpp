// giv-metrics: distortion between meshes for benchmark scripts, as JSON on stdout.
//   giv-metrics REF DEC [--samples N] [--peak P] [--seed S] [--every K]
//       REF and DEC are mesh files, or folders of frames paired in natural order (--every K: only
//       frames 0, K, 2K, ...).
//   giv-metrics --bd-rate ANCHOR TEST     curves as "rate:quality,rate:quality,..."
// Exit status: 0 ok, 2 usage, 3 unreadable input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "mesh_metrics.hpp"
#include "mesh_read.hpp"
#include "natural_order.hpp"

namespace fs = std::filesystem;
using namespace giv::metrics;

namespace {

std::vector<std::string> list_meshes(const std::string& path) {
  std::vector<std::string> out;
  if (!fs::is_directory(path)) return {path};
  for (const auto& e : fs::directory_iterator(path)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".ply" || ext == ".obj" || ext == ".PLY" || ext == ".OBJ")
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end(), natural_less);
  return out;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

bool parse_curve(const std::string& s, std::vector<std::pair<double, double>>* out) {
  size_t pos = 0;
  while (pos < s.size()) {
    size_t comma = s.find(',', pos);
    if (comma == std::string::npos) comma = s.size();
    const std::string item = s.substr(pos, comma - pos);
    const size_t colon = item.find(':');
    if (colon == std::string::npos) return false;
    out->push_back(
        {std::atof(item.substr(0, colon).c_str()), std::atof(item.substr(colon + 1).c_str())});
    pos = comma + 1;
  }
  return !out->empty();
}

int usage() {
  std::fprintf(stderr,
               "usage: giv-metrics REF DEC [--samples N] [--peak P] [--seed S] [--every K]\n"
               "       giv-metrics --bd-rate ANCHOR TEST   (curves as rate:quality,...)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> pos;
  Options opt;
  bool bd = false;
  int every = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (a == "--bd-rate") {
      bd = true;
    } else if (a == "--samples" || a == "--peak" || a == "--seed" || a == "--every") {
      const char* v = value();
      if (!v) return usage();
      if (a == "--samples") opt.samples = std::atoll(v);
      if (a == "--peak") opt.peak = std::atof(v);
      if (a == "--seed") opt.seed = std::strtoull(v, nullptr, 0);
      if (a == "--every") every = std::max(1, std::atoi(v));
    } else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      pos.push_back(a);
    }
  }
  if (pos.size() != 2) return usage();
  if (bd) {
    std::vector<std::pair<double, double>> anchor, test;
    if (!parse_curve(pos[0], &anchor) || !parse_curve(pos[1], &test)) return usage();
    std::printf("{\"bd_rate_percent\": %s, \"interpolation\": \"pchip\"}\n",
                num(bd_rate(anchor, test)).c_str());
    return 0;
  }
  std::vector<std::string> ra = list_meshes(pos[0]), rb = list_meshes(pos[1]);
  if (ra.size() != rb.size() || ra.empty()) {
    std::fprintf(stderr, "giv-metrics: %zu reference frames but %zu decoded frames\n", ra.size(),
                 rb.size());
    return 3;
  }
  if (every > 1) {
    std::vector<std::string> a2, b2;
    for (size_t i = 0; i < ra.size(); i += every) a2.push_back(ra[i]), b2.push_back(rb[i]);
    ra.swap(a2), rb.swap(b2);
  }
  double sh = 0, smean = 0, srms2 = 0, sms = 0, sms2 = 0, sms_m = 0, sms2_m = 0, maxh = 0;
  double snd = 0, snw = 0, snvd = 0, snvw = 0;
  std::printf("{\"samples_per_surface\": %lld, \"frames\": [\n",
              static_cast<long long>(opt.samples));
  for (size_t i = 0; i < ra.size(); ++i) {
    Mesh a, b;
    std::string err;
    if (!read_mesh(ra[i], &a, &err) || !read_mesh(rb[i], &b, &err)) {
      std::fprintf(stderr, "giv-metrics: %s\n", err.c_str());
      return 3;
    }
    const Report r = compare(a, b, opt);
    std::printf(
        "  {\"ref\": \"%s\", \"dec\": \"%s\", \"diag\": %s, \"hausdorff\": %s, \"hausdorff_ab\": "
        "%s, "
        "\"hausdorff_ba\": %s, \"mean\": %s, \"rms\": %s, \"rms_ab\": %s, \"rms_ba\": %s, "
        "\"d1_mse\": %s, \"d1_psnr\": %s, \"peak\": %s, \"d2_mse\": %s, \"d2_psnr\": %s, "
        "\"peak_mpeg\": %s, \"d1_psnr_mpeg\": %s, \"d2_psnr_mpeg\": %s, \"normal_deg\": %s, "
        "\"normal_wrong\": %s, \"normal_vertex_deg\": %s, \"normal_vertex_wrong\": %s}%s\n",
        ra[i].c_str(), rb[i].c_str(), num(r.diag).c_str(), num(r.hausdorff).c_str(),
        num(r.hausdorff_ab).c_str(), num(r.hausdorff_ba).c_str(), num(r.mean).c_str(),
        num(r.rms).c_str(), num(r.rms_ab).c_str(), num(r.rms_ba).c_str(), num(r.d1_mse).c_str(),
        num(r.d1_psnr).c_str(), num(r.peak).c_str(), num(r.d2_mse).c_str(), num(r.d2_psnr).c_str(),
        num(r.peak_mpeg).c_str(), num(r.d1_psnr_mpeg).c_str(), num(r.d2_psnr_mpeg).c_str(),
        num(r.normals.mean_deg).c_str(), num(r.normals.wrong_fraction).c_str(),
        num(r.normals_vertex.mean_deg).c_str(), num(r.normals_vertex.wrong_fraction).c_str(),
        i + 1 < ra.size() ? "," : "");
    std::fflush(stdout);
    sh += r.hausdorff, smean += r.mean, srms2 += r.rms * r.rms;
    // MSEs normalized by the frame's peak so that frames of different size average fairly.
    sms += r.d1_mse / (r.peak * r.peak), sms2 += r.d2_mse / (r.peak * r.peak);
    sms_m += r.d1_mse / (r.peak_mpeg * r.peak_mpeg),
        sms2_m += r.d2_mse / (r.peak_mpeg * r.peak_mpeg);
    snd += r.normals.mean_deg, snw += r.normals.wrong_fraction;
    snvd += r.normals_vertex.mean_deg, snvw += r.normals_vertex.wrong_fraction;
    maxh = std::max(maxh, r.hausdorff);
  }
  const double n = static_cast<double>(ra.size());
  auto psnr = [&](double mse_sum) {
    return num(mse_sum > 0 ? 10 * std::log10(3 / (mse_sum / n)) : INFINITY);
  };
  std::printf(
      "], \"summary\": {\"frames\": %zu, \"hausdorff_mean\": %s, \"hausdorff_max\": %s, "
      "\"mean\": %s, \"rms\": %s, \"d1_psnr\": %s, \"d2_psnr\": %s, \"d1_psnr_mpeg\": %s, "
      "\"d2_psnr_mpeg\": %s, \"normal_deg\": %s, \"normal_wrong\": %s, \"normal_vertex_deg\": "
      "%s, \"normal_vertex_wrong\": %s}}\n",
      ra.size(), num(sh / n).c_str(), num(maxh).c_str(), num(smean / n).c_str(),
      num(std::sqrt(srms2 / n)).c_str(), psnr(sms).c_str(), psnr(sms2).c_str(), psnr(sms_m).c_str(),
      psnr(sms2_m).c_str(), num(snd / n).c_str(), num(snw / n).c_str(), num(snvd / n).c_str(),
      num(snvw / n).c_str());
  return 0;
}
