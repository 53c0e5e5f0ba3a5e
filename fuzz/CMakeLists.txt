# Fuzz targets (fuzz/README.md). Two ways to build every fuzz_*.cpp:
#  - GIV_BUILD_FUZZ=ON (clang): libFuzzer binaries with ASan + UBSan, against a copy of libdec
#    compiled with coverage instrumentation and the same sanitizers (giv_dec_fuzz).
#  - otherwise: plain replay binaries (replay_main.cpp) against giv_dec_static.
# Either way ctest replays each target over its committed corpus fuzz/corpus/<target>/
# (label fuzz_replay). fuzz/run.sh and fuzz/ci.sh run the libFuzzer binaries.
set(GIV_FUZZ_ENGINE OFF)
if(GIV_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GIV_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(GIV_FUZZ_ENGINE ON)
  set(GIV_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  file(GLOB GIV_FUZZ_DEC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libdec/src/*.cpp)
  add_library(giv_dec_fuzz STATIC ${GIV_FUZZ_DEC_SOURCES})
  target_include_directories(giv_dec_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/libdec/include)
  target_compile_definitions(giv_dec_fuzz PUBLIC GIV_DEC_STATIC)
  target_compile_options(giv_dec_fuzz PRIVATE -ffp-contract=off -fsanitize=fuzzer-no-link
                         ${GIV_FUZZ_SAN})
  set(GIV_FUZZ_DEC giv_dec_fuzz)
else()
  set(GIV_FUZZ_DEC giv_dec_static)
endif()

pkg_check_modules(FUZZ_ZSTD IMPORTED_TARGET libzstd)

# giv_fuzz_target(NAME [REQUIRES files...] [LIBS targets...] [TARGETS targets that must exist])
# REQUIRES: source files the target needs (it is skipped while they are absent from the tree).
function(giv_fuzz_target name)
  cmake_parse_arguments(F "NO_DEC" "" "REQUIRES;LIBS;TARGETS" ${ARGN})
  foreach(f IN LISTS F_REQUIRES ITEMS fuzz/${name}.cpp)
    if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${f})
      message(STATUS "fuzz: ${name} skipped (${f} missing)")
      return()
    endif()
  endforeach()
  foreach(t IN LISTS F_TARGETS)
    if(NOT TARGET ${t})
      message(STATUS "fuzz: ${name} skipped (target ${t} not built)")
      return()
    endif()
  endforeach()
  if(GIV_FUZZ_ENGINE)
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${GIV_FUZZ_SAN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer ${GIV_FUZZ_SAN})
  else()
    add_executable(${name} ${name}.cpp replay_main.cpp)
  endif()
  # Oracles in the targets transcribe normative float32 rules: no contraction there either.
  target_compile_options(${name} PRIVATE -ffp-contract=off)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/libdec/src)
  if(F_NO_DEC)  # links libdec through its LIBS (e.g. giv_enc): do not mix in a second copy
    target_link_libraries(${name} PRIVATE ${F_LIBS})
  else()
    target_link_libraries(${name} PRIVATE ${F_LIBS} ${GIV_FUZZ_DEC})
  endif()
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(GIV_BUILD_TESTS AND EXISTS ${corpus})
    if(GIV_FUZZ_ENGINE)
      add_test(NAME fuzz_replay_${name} COMMAND ${name} -runs=0 -rss_limit_mb=2560 ${corpus})
    else()
      add_test(NAME fuzz_replay_${name} COMMAND ${name} ${corpus})
    endif()
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz_replay TIMEOUT 300)
  endif()
endfunction()

if(FUZZ_ZSTD_FOUND)
  giv_fuzz_target(fuzz_zstd LIBS PkgConfig::FUZZ_ZSTD)
endif()
giv_fuzz_target(fuzz_metadata REQUIRES libdec/src/metadata.h libdec/src/metadata.cpp)
giv_fuzz_target(fuzz_reconstruct REQUIRES libdec/src/metadata.h libdec/src/reconstruct.cpp)
giv_fuzz_target(fuzz_container REQUIRES libdec/src/decoder.cpp)
giv_fuzz_target(fuzz_decode REQUIRES libdec/src/decoder.cpp)
giv_fuzz_target(fuzz_roundtrip NO_DEC REQUIRES libenc/include/giv/encoder.hpp
                TARGETS giv_enc giv_dec_avcodec LIBS giv_enc giv_dec_avcodec)
if(TARGET fuzz_roundtrip)
  target_include_directories(fuzz_roundtrip PRIVATE ${PROJECT_SOURCE_DIR}/libenc/src)
endif()

# The tools' parsing paths (issue 23): the encoder's mesh readers, and giv info/verify's reading
# of a .giv file through libdec and the adapter.
giv_fuzz_target(fuzz_mesh_io NO_DEC REQUIRES libenc/include/giv/encoder.hpp
                TARGETS giv_enc LIBS giv_enc)
if(TARGET fuzz_mesh_io)
  target_include_directories(fuzz_mesh_io PRIVATE ${PROJECT_SOURCE_DIR}/libenc/src)
endif()
giv_fuzz_target(fuzz_tools NO_DEC REQUIRES tools/giv_file.cpp tools/decode_util.cpp
                TARGETS giv_enc giv_dec_avcodec giv_metrics LIBS giv_enc giv_dec_avcodec giv_metrics)
if(TARGET fuzz_tools)
  target_sources(fuzz_tools PRIVATE ${PROJECT_SOURCE_DIR}/tools/giv_file.cpp
                 ${PROJECT_SOURCE_DIR}/tools/decode_util.cpp ${PROJECT_SOURCE_DIR}/tools/cli.cpp)
  target_include_directories(fuzz_tools PRIVATE ${PROJECT_SOURCE_DIR}/tools
                             ${PROJECT_SOURCE_DIR}/libenc/src)
endif()
