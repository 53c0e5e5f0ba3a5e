# A project outside the tree using the installed package (tests/cli/install.sh): the decoder, and
# with -DCAPTURE_ENCODER=path/to/examples/capture_encoder.cpp the encoder component too, with
# -DPLAYER=path/to/examples/player.c the libavcodec adapter.
cmake_minimum_required(VERSION 3.16)
project(giv_install_consumer C CXX)
set(CMAKE_CXX_STANDARD 17)
if(CAPTURE_ENCODER)
  find_package(giv REQUIRED COMPONENTS enc)
  add_executable(capture_encoder ${CAPTURE_ENCODER})
  target_link_libraries(capture_encoder PRIVATE giv::enc)
elseif(PLAYER)
  # The player example against the installed decoder and libavcodec adapter.
  find_package(giv REQUIRED COMPONENTS avcodec)
  add_executable(player ${PLAYER})
  target_link_libraries(player PRIVATE giv::dec giv::dec_avcodec)
  set_target_properties(player PROPERTIES LINKER_LANGUAGE CXX)
else()
  find_package(giv REQUIRED)
endif()
add_executable(count_units count_units.c)
target_link_libraries(count_units PRIVATE giv::dec)
set_target_properties(count_units PROPERTIES LINKER_LANGUAGE CXX)  # libgiv_dec.a is C++ inside
