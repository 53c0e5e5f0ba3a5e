# The web player (examples/web): libdec built to WebAssembly with emscripten (Debian's
# `emscripten` package) from libdec's own sources, plus the player's pages, copied together into
# ${CMAKE_CURRENT_BINARY_DIR} (what `giv serve` serves under /player/). Browser tests (label
# browser) drive the system Chromium through puppeteer-core.
find_program(GIV_EMXX em++)
set(GIV_WEB_DIR ${CMAKE_CURRENT_BINARY_DIR})
set(GIV_WEB_PAGES index.html player.mjs worker.mjs giv_dec_api.mjs md5.mjs)
# The native side of the reconstruction speed comparison (the browser test runs both).
if(TARGET giv_dec_avcodec)
  add_executable(giv_reconstruct_time reconstruct_time.c)
  target_link_libraries(giv_reconstruct_time PRIVATE giv::dec giv::dec_avcodec)
  set_target_properties(giv_reconstruct_time PROPERTIES LINKER_LANGUAGE CXX)
endif()
if(NOT GIV_EMXX)
  message(STATUS "web player: em++ not found (Debian package emscripten): WebAssembly decoder not built")
  return()
endif()
file(GLOB GIV_WEB_DEC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libdec/src/*.cpp)
# Debian's emscripten runs its JavaScript optimizer with the system node; Debian keeps acorn in
# /usr/share/nodejs, which a node from elsewhere (nodesource) does not search.
add_custom_command(
  OUTPUT ${GIV_WEB_DIR}/giv_dec.mjs ${GIV_WEB_DIR}/giv_dec.wasm
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs
          ${GIV_EMXX} -Oz -flto -std=c++17 -ffp-contract=off -Wall -Wextra -Wno-deprecated
          -I${PROJECT_SOURCE_DIR}/libdec/include
          ${CMAKE_CURRENT_SOURCE_DIR}/giv_wasm.c ${GIV_WEB_DEC_SOURCES}
          -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createGivDec -sALLOW_MEMORY_GROWTH=1
          -sENVIRONMENT=web,worker -sFILESYSTEM=0 -sEXPORTED_RUNTIME_METHODS=UTF8ToString
          -o ${GIV_WEB_DIR}/giv_dec.mjs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/giv_wasm.c ${GIV_WEB_DEC_SOURCES}
          ${PROJECT_SOURCE_DIR}/libdec/include/giv/giv_dec.h
  COMMENT "emscripten: libdec -> giv_dec.wasm"
  VERBATIM)
set(GIV_WEB_COPIES)
foreach(f ${GIV_WEB_PAGES})
  add_custom_command(OUTPUT ${GIV_WEB_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${GIV_WEB_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND GIV_WEB_COPIES ${GIV_WEB_DIR}/${f})
endforeach()
add_custom_target(giv_web ALL DEPENDS ${GIV_WEB_DIR}/giv_dec.mjs ${GIV_WEB_COPIES})
