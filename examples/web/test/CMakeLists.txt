# Browser tests of the web player (label browser): headless Chromium driven by puppeteer-core
# (npm, installed into the build tree by setup.sh, the fixture every test needs). Registered from
# the root after enable_testing(). Skipped (exit 77, with the reason) when Chromium, node, npm or
# emscripten are missing.
find_program(GIV_NODE node)
find_program(GIV_NPM npm)
find_program(GIV_CHROMIUM NAMES chromium chromium-browser)
set(GIV_WEB_BUILD ${PROJECT_BINARY_DIR}/examples/web)
# giv serve without a browser: ranges, HEAD, keep-alive, refused paths (python3's http.client)
find_program(GIV_PYTHON3 python3)
if(TARGET giv AND GIV_PYTHON3)
  add_test(NAME cli_serve_ranges COMMAND ${GIV_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve_test.py
           $<TARGET_FILE:giv> ${CMAKE_CURRENT_BINARY_DIR}/serve_work)
  set_tests_properties(cli_serve_ranges PROPERTIES LABELS cli TIMEOUT 60)
endif()
set(missing "")
foreach(v GIV_NODE GIV_NPM GIV_CHROMIUM)
  if(NOT ${v})
    string(APPEND missing " ${v}")
  endif()
endforeach()
if(NOT TARGET giv_web)
  string(APPEND missing " em++ (emscripten)")
endif()
if(NOT TARGET giv OR NOT TARGET giv_reconstruct_time)
  string(APPEND missing " giv")
endif()
if(missing)
  add_test(NAME browser_unavailable COMMAND ${CMAKE_COMMAND} -E echo
           "SKIP: browser tests need${missing} (scripts/setup.sh installs chromium emscripten nodejs npm)")
  set_tests_properties(browser_unavailable PROPERTIES LABELS browser SKIP_REGULAR_EXPRESSION "SKIP:")
  return()
endif()
set(env GIV=$<TARGET_FILE:giv> GIV_WEB_DIR=${GIV_WEB_BUILD}
    GIV_WEB_NODE_MODULES=${PROJECT_BINARY_DIR}/web_npm/node_modules GIV_CHROMIUM=${GIV_CHROMIUM}
    GIV_RECONSTRUCT_TIME=$<TARGET_FILE:giv_reconstruct_time>
    GIV_WEB_SKIP_FILE=${GIV_WEB_BUILD}/testdata/skip_reason)
add_test(NAME browser_setup COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup.sh $<TARGET_FILE:giv>
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(browser_setup PROPERTIES LABELS browser FIXTURES_SETUP browser TIMEOUT 900)
set(d ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME browser_conformance COMMAND ${CMAKE_COMMAND} -E env ${env}
         ${GIV_NODE} ${d}/conformance_test.mjs ${PROJECT_SOURCE_DIR}/conformance/vectors)
add_test(NAME browser_player COMMAND ${CMAKE_COMMAND} -E env ${env}
         ${GIV_NODE} ${d}/player_test.mjs ${GIV_WEB_BUILD}/testdata/synth)
add_test(NAME browser_samba COMMAND ${CMAKE_COMMAND} -E env ${env}
         ${GIV_NODE} ${d}/samba_test.mjs ${GIV_WEB_BUILD}/testdata/samba ${GIV_WEB_BUILD}/artifacts)
set_tests_properties(browser_conformance browser_player browser_samba PROPERTIES LABELS browser
  FIXTURES_REQUIRED browser SKIP_RETURN_CODE 77 TIMEOUT 600 RESOURCE_LOCK chromium)
