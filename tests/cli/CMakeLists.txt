# CLI tests: shell scripts driving the `giv` binary (label cli). Each works in its own directory
# under the build tree.
set(GIV_CLI_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})
function(giv_cli_test name script)
  add_test(NAME ${name}
           COMMAND bash ${GIV_CLI_TEST_DIR}/${script} $<TARGET_FILE:giv>
                   ${CMAKE_CURRENT_BINARY_DIR}/${name} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS cli TIMEOUT 600)
endfunction()

giv_cli_test(cli_roundtrip roundtrip.sh 0)
giv_cli_test(cli_roundtrip_genus1 roundtrip.sh 1)
giv_cli_test(cli_errors errors.sh)
giv_cli_test(cli_compare compare.sh)
giv_cli_test(cli_compare_spike compare_spike.sh)
giv_cli_test(cli_samba samba.sh ${PROJECT_SOURCE_DIR})
# Issue 23: hostile files (made by hostile.py), interrupted encodes, recovery, the player's checks.
giv_cli_test(cli_hardening hardening.sh $<$<TARGET_EXISTS:giv_player>:$<TARGET_FILE:giv_player>>)
set_tests_properties(cli_samba PROPERTIES SKIP_RETURN_CODE 77)

# The embedding example (examples/player.c): chunked reading, tier choice, seek, decode range.
if(TARGET giv_player)
  add_test(NAME example_player
           COMMAND bash ${GIV_CLI_TEST_DIR}/player.sh $<TARGET_FILE:giv> ${CMAKE_CURRENT_BINARY_DIR}/example_player
                   $<TARGET_FILE:giv_player>)
  set_tests_properties(example_player PROPERTIES LABELS "cli;example" TIMEOUT 600)
endif()

# The encoder embedding example (examples/capture_encoder.cpp): frames streamed in one at a time.
if(TARGET giv_capture_encoder)
  add_test(NAME example_capture_encoder
           COMMAND bash ${GIV_CLI_TEST_DIR}/capture_encoder.sh $<TARGET_FILE:giv>
                   ${CMAKE_CURRENT_BINARY_DIR}/example_capture_encoder $<TARGET_FILE:giv_capture_encoder>)
  set_tests_properties(example_capture_encoder PROPERTIES LABELS "cli;example" TIMEOUT 600)
endif()

# The installed package (CMake config with the enc component, and pkg-config) used by a project
# outside the tree.
if(TARGET giv)
  add_test(NAME cli_install
           COMMAND bash ${GIV_CLI_TEST_DIR}/install.sh $<TARGET_FILE:giv>
                   ${CMAKE_CURRENT_BINARY_DIR}/cli_install ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   $<$<TARGET_EXISTS:giv_enc>:${PROJECT_SOURCE_DIR}/examples/capture_encoder.cpp>)
  set_tests_properties(cli_install PROPERTIES LABELS cli TIMEOUT 600)
endif()
