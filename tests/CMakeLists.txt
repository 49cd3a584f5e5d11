find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per layer so that a layer can be built and run on its own.
function(rtls_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT srcs)  # a layer whose tests are still being written
    return()
  endif()
  add_executable(test_${name} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
  target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(test_${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main rtls_warnings)
  target_compile_definitions(test_${name} PRIVATE RTLS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  RTLS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(name STREQUAL "core")
    rtls_pch(test_core <gtest/gtest.h> <nlohmann/json.hpp>)
  else()
    rtls_pch_reuse(test_${name} test_core)
  endif()
  # A few test files a unit: each one re-reads the precompiled header and instantiates GoogleTest's
  # templates again, which was a third of a test file's compile time.
  set_target_properties(test_${name} PROPERTIES UNITY_BUILD ${RTLS_UNITY} UNITY_BUILD_BATCH_SIZE 6)
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

rtls_test(core LIBS rtls_core)
rtls_test(ranging LIBS rtls_ranging rtls_io)
rtls_test(models LIBS rtls_models)
rtls_test(solve LIBS rtls_solve rtls_quality)
rtls_test(quality LIBS rtls_quality rtls_solve)
rtls_test(io LIBS rtls_io)
rtls_test(eval LIBS rtls_eval rtls_io)
rtls_test(engine LIBS rtls_engine)
rtls_test(track LIBS rtls_track rtls_engine rtls_io rtls_eval)
rtls_test(calib LIBS rtls_calib rtls_sim rtls_io rtls_engine)
rtls_test(nlos LIBS rtls_nlos rtls_io rtls_solve)
rtls_test(sim LIBS rtls_sim rtls_io rtls_eval)
rtls_test(serve LIBS rtls_serve)
# The network clients of the server tests (Beast, TLS) and their test certificates, built once for both
# programs that use them.
add_library(rtls_test_net STATIC support/http_test_client.cpp support/https_test_client.cpp support/test_tls.cpp)
target_include_directories(rtls_test_net PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rtls_test_net PUBLIC rtls_serve PRIVATE rtls_warnings)
if(TARGET test_serve)  # the real-broker fixture (tests/support/mosquitto_broker.hpp)
  target_sources(test_serve PRIVATE support/mosquitto_broker.cpp)
  target_link_libraries(test_serve PRIVATE rtls_test_net)
endif()
rtls_test(cli LIBS rtls nlohmann_json::nlohmann_json rtls_test_net)
add_dependencies(test_cli rtls_cli)

# libFuzzer runs of the wire decoders (clang; scripts/fuzz.sh builds them outside this build tree).
option(RTLS_FUZZ "Add the fuzz.wire test (scripts/fuzz.sh --time 15)" OFF)
if(RTLS_FUZZ)
  add_test(NAME fuzz.wire COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --time 15 --out ${PROJECT_BINARY_DIR}/fuzz)
  set_tests_properties(fuzz.wire PROPERTIES LABELS fuzz TIMEOUT 600)
endif()
# The README's commands as written, into a scratch folder (tools/check_readme.py); not under the
# sanitizers: it checks the commands, which the plain build already does.
find_program(RTLS_PYTHON3 python3)
if(RTLS_PYTHON3 AND NOT RTLS_SANITIZE)
  add_test(NAME readme.commands COMMAND ${RTLS_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/check_readme.py
                                        --root ${PROJECT_SOURCE_DIR} --rtls $<TARGET_FILE:rtls_cli>
                                        --out ${PROJECT_BINARY_DIR}/test-scratch/readme)
  set_tests_properties(readme.commands PROPERTIES LABELS readme TIMEOUT 600)
endif()
# The web view end to end in headless Chromium (tests/web/e2e.mjs; exits 77 = skipped without
# web/node_modules/playwright-core or /usr/bin/chromium).
find_program(RTLS_NODE node)
if(RTLS_NODE)
  add_test(NAME web.e2e COMMAND ${RTLS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/e2e.mjs --rtls $<TARGET_FILE:rtls_cli>
                                --out ${PROJECT_BINARY_DIR}/artifacts)
  set_tests_properties(web.e2e PROPERTIES LABELS web TIMEOUT 180 SKIP_RETURN_CODE 77)
  add_test(NAME web.nlos_links COMMAND ${RTLS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/nlos_links.mjs
                               --rtls $<TARGET_FILE:rtls_cli> --out ${PROJECT_BINARY_DIR}/artifacts)
  set_tests_properties(web.nlos_links PROPERTIES LABELS web TIMEOUT 120 SKIP_RETURN_CODE 77)
  add_test(NAME web.token_tls COMMAND ${RTLS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/token_tls.mjs
                              --rtls $<TARGET_FILE:rtls_cli>)
  set_tests_properties(web.token_tls PROPERTIES LABELS web TIMEOUT 120 SKIP_RETURN_CODE 77)
  add_test(NAME web.geometry COMMAND ${RTLS_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/geometry_test.mjs)
  set_tests_properties(web.geometry PROPERTIES LABELS web TIMEOUT 30)
  add_test(NAME web.zones COMMAND ${RTLS_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/zones_test.mjs)
  set_tests_properties(web.zones PROPERTIES LABELS web TIMEOUT 30)
endif()
