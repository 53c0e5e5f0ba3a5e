# examples/player.c: a C program embedding libdec as a player would. It links only libdec and the
# optional libavcodec adapter (the adapter is C++, hence the C++ linker).
if(TARGET giv_dec_avcodec)
  add_executable(giv_player player.c)
  target_link_libraries(giv_player PRIVATE giv::dec giv::dec_avcodec)
  set_target_properties(giv_player PROPERTIES LINKER_LANGUAGE CXX)
endif()

# examples/capture_encoder.cpp: a capture pipeline streaming frames (new connectivity every frame)
# into giv::Encoder through its public header (tests/cli/capture_encoder.sh runs it).
if(TARGET giv_enc)
  add_executable(giv_capture_encoder capture_encoder.cpp)
  target_link_libraries(giv_capture_encoder PRIVATE giv::enc)
endif()

# examples/web: the browser player (libdec in WebAssembly, WebCodecs, WebGL2).
add_subdirectory(web)
