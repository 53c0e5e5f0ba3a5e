# Conformance suite (conformance/README.md): vectors, must_reject files, the runner and its tests.
# giv_conformance (runner): libdec + the libavcodec adapter. giv_conformance_gen (vector
# generator): the container writer, libenc's H.264 encoder and the adapter; it needs no libenc
# beyond h264_encoder.cpp.
if(NOT TARGET giv_dec_avcodec)
  message(STATUS "conformance: skipped (libavcodec adapter not built)")
  return()
endif()

add_executable(giv_conformance runner.cpp)
target_include_directories(giv_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/libdec/src)
target_link_libraries(giv_conformance PRIVATE giv_dec_avcodec giv_dec_static)

set(GIV_CONF_DIR ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME conformance_md5_self_test COMMAND giv_conformance --self-test)
add_test(NAME conformance_vectors COMMAND giv_conformance --vectors ${GIV_CONF_DIR}/vectors)
add_test(NAME conformance_must_reject COMMAND giv_conformance --must-reject ${GIV_CONF_DIR}/must_reject)
set_tests_properties(conformance_md5_self_test conformance_vectors conformance_must_reject
                     PROPERTIES LABELS conformance TIMEOUT 300)

if(TARGET giv_writer)
  set(GIV_CONF_CLI "")
  if(TARGET giv)
    set(GIV_CONF_CLI $<TARGET_FILE:giv>)
  endif()
  pkg_check_modules(CONF_AV IMPORTED_TARGET libavcodec libavutil)
  add_executable(giv_conformance_gen make_vectors.cpp ${PROJECT_SOURCE_DIR}/libenc/src/h264_encoder.cpp)
  target_include_directories(giv_conformance_gen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/fuzz ${PROJECT_SOURCE_DIR}/libenc/src
                             ${PROJECT_SOURCE_DIR}/libenc/include
                             ${PROJECT_SOURCE_DIR}/libdec/src)
  target_compile_options(giv_conformance_gen PRIVATE -ffp-contract=off)
  target_link_libraries(giv_conformance_gen PRIVATE giv_writer giv_dec_avcodec PkgConfig::CONF_AV)
  # The committed vectors must be what the recipes produce today (regenerate on purpose with
  # conformance/generate.sh --update).
  add_test(NAME conformance_recipes_unchanged
           COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:giv_conformance_gen> -DGIV=${GIV_CONF_CLI}
                   -DSRC=${GIV_CONF_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/regen
                   -P ${GIV_CONF_DIR}/compare_regen.cmake)
  set_tests_properties(conformance_recipes_unchanged PROPERTIES LABELS conformance TIMEOUT 600)
endif()

# The OpenH264 path (Debian: libopenh264-dev): an independent H.264 decoder, the one closest to
# what hardware and browsers take, decodes every luma-tiles tier of the vectors to the same planes
# and meshes as libavcodec.
pkg_check_modules(OPENH264 IMPORTED_TARGET openh264)
if(OPENH264_FOUND)
  add_executable(giv_openh264_decode openh264_decoder.cpp)
  target_include_directories(giv_openh264_decode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(giv_openh264_decode PRIVATE giv_dec_static PkgConfig::OPENH264)
  add_test(NAME conformance_vectors_openh264
           COMMAND giv_conformance --vectors ${GIV_CONF_DIR}/vectors
                   --decoder $<TARGET_FILE:giv_openh264_decode> --picture-layout 1)
  set_tests_properties(conformance_vectors_openh264 PROPERTIES LABELS conformance TIMEOUT 300)
else()
  message(STATUS "conformance: OpenH264 cross-check skipped (libopenh264-dev not found)")
endif()
