// The conformance must_reject files (conformance/must_reject/) as gtests: each damaged file must
// give exactly its expected status, also when pushed one byte at a time with bounded pushes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../../conformance/json.h"
#include "giv/giv_dec.h"

namespace {

namespace fs = std::filesystem;

fs::path reject_dir() { return fs::path(__FILE__).parent_path() / "../../conformance/must_reject"; }

std::vector<uint8_t> read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// First status that is neither OK nor END_OF_STREAM (OK if none) of a full decode.
giv_status decode(const std::vector<uint8_t>& f, bool bytewise) {
  giv_decoder* dec = nullptr;
  EXPECT_EQ(giv_decoder_create(nullptr, &dec), GIV_OK);
  giv_status st = GIV_OK;
  giv_access_unit au;
  if (!bytewise) {
    st = giv_decoder_push(dec, f.data(), f.size(), nullptr);
  } else {
    for (size_t i = 0; i < f.size() && st == GIV_OK;) {
      size_t consumed = 0;
      st = giv_decoder_push(dec, f.data() + i, 1, &consumed);
      i += consumed;
      giv_status n = GIV_OK;
      while (st == GIV_OK && (n = giv_decoder_next_access_unit(dec, &au)) == GIV_OK) {
      }
      if (st == GIV_OK && n != GIV_ERR_NEED_MORE_DATA && n != GIV_END_OF_STREAM) st = n;
    }
  }
  if (st == GIV_OK) st = giv_decoder_end_of_input(dec);
  giv_sequence_info info;
  if (st == GIV_OK) st = giv_decoder_get_info(dec, &info);
  while (st == GIV_OK) st = giv_decoder_next_access_unit(dec, &au);
  giv_decoder_destroy(&dec);
  return st == GIV_END_OF_STREAM ? GIV_OK : st;
}

TEST(MustReject, EveryFileGivesItsExactStatus) {
  const fs::path dir = reject_dir();
  if (!fs::exists(dir / "expected.json")) GTEST_SKIP() << "conformance/must_reject not found";
  const auto text = read(dir / "expected.json");
  giv::conf::Json j;
  ASSERT_TRUE(giv::conf::JsonParser(std::string(text.begin(), text.end())).parse(&j));
  const giv::conf::Json& cases = j["cases"];
  ASSERT_GT(cases.size(), 40u);
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string id = cases[i]["id"].str;
    // Layer "video" (wrong tile geometry): the container and metadata are fine; the picture is
    // refused at reconstruction, which giv_conformance --must-reject checks with libavcodec.
    const std::string want = cases[i]["layer"].str == "video" ? "GIV_OK" : cases[i]["status"].str;
    const auto f = read(dir / (id + ".giv"));
    EXPECT_EQ(giv_status_name(decode(f, false)), want) << id << " (one push)";
    EXPECT_EQ(giv_status_name(decode(f, true)), want) << id << " (byte by byte, bounded)";
  }
}

}  // namespace
