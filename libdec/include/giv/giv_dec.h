/* GIV decoder: public C API (C99-compatible). Skeleton: the status codes are fixed here; the
 * decoder API below them is completed by the libdec owner. */
#ifndef GIV_DEC_H
#define GIV_DEC_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) && !defined(GIV_DEC_STATIC)
#if defined(GIV_DEC_BUILDING)
#define GIV_API __declspec(dllexport)
#else
#define GIV_API __declspec(dllimport)
#endif
#elif defined(__GNUC__)
#define GIV_API __attribute__((visibility("default")))
#else
#define GIV_API
#endif

#if defined(__GNUC__)
#define GIV_NODISCARD __attribute__((warn_unused_result))
#else
#define GIV_NODISCARD
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Every libdec call returns one of these. Codes are stable; new ones are only ever appended. */
typedef enum giv_status {
  GIV_OK = 0,
  GIV_ERR_INVALID_ARG = -1,    /* caller error: null pointer, bad tier, wrong buffer size */
  GIV_ERR_NEED_MORE_DATA = -2, /* not an error: push more bytes, then call again */
  GIV_ERR_TRUNCATED = -3,      /* the input ended inside a structure (after end of input) */
  GIV_ERR_CORRUPT = -4,        /* CRC mismatch, reserved bit set, inconsistent field */
  GIV_ERR_UNSUPPORTED = -5,    /* newer major version, unknown critical chunk or feature */
  GIV_ERR_LIMIT = -6,          /* a configured or format limit would be exceeded */
  GIV_ERR_OUT_OF_MEMORY = -7,  /* an allocation failed */
  GIV_ERR_INTERNAL = -8,       /* a libdec invariant broke: a bug, please report */
  GIV_END_OF_STREAM = 1        /* not an error: no more access units / frames */
} giv_status;

/* Static name of a status code ("GIV_ERR_CORRUPT", ...). Never NULL. */
GIV_API const char* giv_status_name(giv_status status);

#ifdef __cplusplus
}
#endif

#endif /* GIV_DEC_H */
