// Compiled with only libenc/include and Eigen on the include path (giv_enc_header_check): the build
// fails if the public encoder header starts to reach into the encoder's or the decoder's sources.
#include "giv/encoder.hpp"

namespace {
[[maybe_unused]] giv::EncoderOptions header_check_options;
}  // namespace
