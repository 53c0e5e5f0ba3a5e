# A project outside the tree using the installed decoder package (tests/cli/install.sh).
cmake_minimum_required(VERSION 3.16)
project(giv_install_consumer C CXX)
find_package(giv REQUIRED)
add_executable(count_units count_units.c)
target_link_libraries(count_units PRIVATE giv::dec)
set_target_properties(count_units PROPERTIES LINKER_LANGUAGE CXX)  # libgiv_dec.a is C++ inside
