file(GLOB GIV_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GIV_CLI_SOURCES AND TARGET giv_dec_avcodec)
  add_executable(giv ${GIV_CLI_SOURCES})
  target_link_libraries(giv PRIVATE giv_enc giv_dec_avcodec giv_metrics)
  # giv serve: where the web player is built (examples/web); --player overrides it.
  target_compile_definitions(giv PRIVATE GIV_WEB_PLAYER_DIR="${PROJECT_BINARY_DIR}/examples/web")
  install(TARGETS giv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
