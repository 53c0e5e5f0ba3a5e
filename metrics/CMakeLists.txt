# giv_metrics: distortion metrics for the benchmarks (standard library only), the giv-metrics tool
# and its unit tests.
add_library(giv_metrics STATIC mesh_metrics.cpp mesh_read.cpp natural_order.cpp)
target_include_directories(giv_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(giv-metrics giv_metrics_tool.cpp)
target_link_libraries(giv-metrics PRIVATE giv_metrics)

if(GIV_BUILD_TESTS)
  enable_testing()
  find_package(GTest QUIET)
  if(GTest_FOUND)
    add_executable(giv_metrics_tests tests/metrics_test.cpp tests/resample_watch_test.cpp)
    target_link_libraries(giv_metrics_tests PRIVATE giv_metrics GTest::gtest_main)
    add_test(NAME giv_metrics_tests COMMAND giv_metrics_tests)
  endif()
endif()
