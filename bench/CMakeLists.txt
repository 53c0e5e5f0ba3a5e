find_package(benchmark QUIET)
file(GLOB GIV_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(benchmark_FOUND AND GIV_BENCH_SOURCES)
  pkg_check_modules(BENCH_ZSTD IMPORTED_TARGET libzstd)
  foreach(src ${GIV_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libdec/src)
    target_link_libraries(${name} PRIVATE giv_dec_static benchmark::benchmark)
    if(BENCH_ZSTD_FOUND)
      target_link_libraries(${name} PRIVATE PkgConfig::BENCH_ZSTD)
    endif()
    if(TARGET giv_enc)
      target_link_libraries(${name} PRIVATE giv_enc)
      target_compile_definitions(${name} PRIVATE GIV_HAVE_ENCODER=1)
    endif()
    if(TARGET giv_dec_avcodec)
      target_link_libraries(${name} PRIVATE giv_dec_avcodec)
      target_compile_definitions(${name} PRIVATE GIV_HAVE_AVCODEC_ADAPTER=1)
    endif()
  endforeach()
endif()

# Non-benchmark helpers for the scripts (bench/run.sh, bench/rd.py).
if(TARGET giv_enc AND TARGET giv_dec_avcodec)
  add_executable(giv-bench giv_bench_tool.cpp mesh_render.cpp)
  target_link_libraries(giv-bench PRIVATE giv_enc giv_dec_avcodec giv_metrics)
endif()

# A mistyped option must stop the measurement, not run it with the defaults.
if(TARGET giv-bench AND GIV_BUILD_TESTS)
  add_test(NAME bench_tool_refuses_unknown_options
           COMMAND giv-bench encode ${CMAKE_CURRENT_SOURCE_DIR} unused.giv --qp 30 --gopp 3)
  set_tests_properties(bench_tool_refuses_unknown_options PROPERTIES LABELS cli
                       PASS_REGULAR_EXPRESSION "unknown option or missing value: '--gopp'")
endif()

# giv-bench render writes a valid PNG of a frame and its decode, and shows reversed faces.
if(TARGET giv-bench AND TARGET giv AND GIV_BUILD_TESTS)
  add_test(NAME bench_render
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_test.sh $<TARGET_FILE:giv-bench>
                   $<TARGET_FILE:giv> ${CMAKE_CURRENT_BINARY_DIR}/bench_render)
  set_tests_properties(bench_render PROPERTIES LABELS cli TIMEOUT 300)
endif()
