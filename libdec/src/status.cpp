#include "giv/giv_dec.h"

extern "C" const char* giv_status_name(giv_status status) {
  switch (status) {
    case GIV_OK: return "GIV_OK";
    case GIV_ERR_INVALID_ARG: return "GIV_ERR_INVALID_ARG";
    case GIV_ERR_NEED_MORE_DATA: return "GIV_ERR_NEED_MORE_DATA";
    case GIV_ERR_TRUNCATED: return "GIV_ERR_TRUNCATED";
    case GIV_ERR_CORRUPT: return "GIV_ERR_CORRUPT";
    case GIV_ERR_UNSUPPORTED: return "GIV_ERR_UNSUPPORTED";
    case GIV_ERR_LIMIT: return "GIV_ERR_LIMIT";
    case GIV_ERR_OUT_OF_MEMORY: return "GIV_ERR_OUT_OF_MEMORY";
    case GIV_ERR_INTERNAL: return "GIV_ERR_INTERNAL";
    case GIV_END_OF_STREAM: return "GIV_END_OF_STREAM";
  }
  return "GIV_ERR_UNKNOWN";
}
