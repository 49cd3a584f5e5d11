cmake_minimum_required(VERSION 3.22)
project(uwb-rtls VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(RTLS_WERROR "Treat warnings as errors" ON)
option(RTLS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RTLS_BUILD_TESTS "Build the test suite" ON)
option(RTLS_BUILD_BENCH "Build the Google Benchmark programs" ON)

option(RTLS_UNITY "Unity builds of the libraries and test programs (a few sources a unit)" ON)
option(RTLS_PCH "Precompile the heavy common headers (standard library, Eigen, fmt; GoogleTest, CLI11, Beast where used)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Without this sloppiness ccache declines every compilation that uses a precompiled header.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
                                  ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
# XGBoost's C API for the NLOS classifiers (Debian libxgboost-dev). Its CMake package file also
# names the `xgboost` command-line program, which Debian ships separately, so find the library.
find_path(XGBOOST_INCLUDE_DIR xgboost/c_api.h REQUIRED)
find_library(XGBOOST_LIBRARY xgboost REQUIRED)
add_library(rtls_xgboost INTERFACE)
target_include_directories(rtls_xgboost SYSTEM INTERFACE ${XGBOOST_INCLUDE_DIR})
target_link_libraries(rtls_xgboost INTERFACE ${XGBOOST_LIBRARY})
# OpenCV's ml module (Debian libopencv-ml-dev ships no CMake package or .pc without libopencv-dev).
find_path(OPENCV_INCLUDE_DIR opencv2/ml.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_ML_LIBRARY opencv_ml REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
add_library(rtls_opencv_ml INTERFACE)
target_include_directories(rtls_opencv_ml SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(rtls_opencv_ml INTERFACE ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY})
# libsvm for the SVM channel classifier (Debian libsvm-dev: a header and a library, no CMake package).
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)
add_library(rtls_libsvm INTERFACE)
target_include_directories(rtls_libsvm SYSTEM INTERFACE ${LIBSVM_INCLUDE_DIR})
target_link_libraries(rtls_libsvm INTERFACE ${LIBSVM_LIBRARY})
find_package(Boost 1.74 REQUIRED)  # header-only parts: Asio, Beast
find_package(SQLite3 REQUIRED)
find_package(OpenSSL 3 REQUIRED)  # TLS of the server (Beast), token digests
find_package(PROJ 9 REQUIRED CONFIG)  # georeference: site frame to WGS84
find_package(spdlog REQUIRED)  # the server's log
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)

add_library(rtls_warnings INTERFACE)
target_compile_options(rtls_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                               -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(RTLS_WERROR)
  target_compile_options(rtls_warnings INTERFACE -Werror)
endif()
if(RTLS_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 false positives inside libstdc++'s std::string (PR 105329, 105651): they are reported once the
  # standard headers come from a precompiled header, where they no longer count as system headers.
  target_compile_options(rtls_warnings INTERFACE -Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread
                                                 -Wno-restrict)
endif()
if(RTLS_UNITY AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # In a unity unit every source is an included file, where GCC reads a class with a member from an
  # anonymous namespace as a header's mistake; in a source file it is the intended private helper.
  target_compile_options(rtls_warnings INTERFACE -Wno-subobject-linkage)
endif()
if(RTLS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Parsing these headers is ~3 s of every translation unit (of 10-40 s): parsed once per target instead.
set(RTLS_PCH_HEADERS <algorithm> <array> <cmath> <optional> <random> <string> <string_view> <vector> <Eigen/Dense>
                     <fmt/format.h>)
function(rtls_pch target)
  if(RTLS_PCH)
    target_precompile_headers(${target} PRIVATE ${RTLS_PCH_HEADERS} ${ARGN})
  endif()
endfunction()
# Building a precompiled header costs ~10 s; targets with the same flags share one (GCC refuses, and
# -Winvalid-pch with -Werror fails the build, if the flags ever stop matching).
function(rtls_pch_reuse target host)
  if(RTLS_PCH)
    target_precompile_headers(${target} REUSE_FROM ${host})
  endif()
endfunction()

# One static library per layer; dependencies point one way (see docs/architecture.md).
function(rtls_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs)  # a layer still being written: keep the target so that its dependents configure
    set(srcs ${CMAKE_BINARY_DIR}/empty_${name}.cpp)
    file(WRITE ${srcs} "// empty layer ${name}\n")
  endif()
  add_library(rtls_${name} STATIC ${srcs})
  # Four sources a unit: the common headers are parsed and their templates instantiated once per unit
  # (docs/performance.md, Build and CI time). Names in anonymous namespaces must differ across a layer.
  set_target_properties(rtls_${name} PROPERTIES UNITY_BUILD ${RTLS_UNITY} UNITY_BUILD_BATCH_SIZE 4)
  target_include_directories(rtls_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(rtls_${name} PUBLIC Eigen3::Eigen ${M_DEPS} PRIVATE rtls_warnings)
  if(name STREQUAL "core" OR name STREQUAL "serve")
    rtls_pch(rtls_${name})
  else()
    rtls_pch_reuse(rtls_${name} rtls_core)
  endif()
endfunction()

rtls_module(core DEPS fmt::fmt)
rtls_module(ranging DEPS rtls_core)
rtls_module(models DEPS rtls_core)
rtls_module(solve DEPS rtls_models)
rtls_module(track DEPS rtls_models rtls_solve)
rtls_module(quality DEPS rtls_models)
rtls_module(calib DEPS rtls_solve rtls_quality Ceres::ceres)
rtls_module(nlos DEPS rtls_core nlohmann_json::nlohmann_json)
# Private: no public header of the layer includes them, so their include paths stay out of every
# dependent's compile line (and the dependents' objects out of a rebuild when they change).
target_link_libraries(rtls_nlos PRIVATE rtls_xgboost rtls_opencv_ml rtls_libsvm)
rtls_module(sim DEPS rtls_quality rtls_solve rtls_ranging yaml-cpp)

rtls_module(eval DEPS rtls_core)
rtls_module(io DEPS rtls_eval rtls_ranging rtls_nlos nlohmann_json::nlohmann_json)
rtls_module(engine DEPS rtls_solve rtls_track rtls_quality rtls_io rtls_nlos Threads::Threads)
rtls_module(report DEPS rtls_eval rtls_io)
rtls_module(serve DEPS rtls_engine rtls_sim rtls_io Boost::headers SQLite::SQLite3 PkgConfig::MOSQUITTO
                       OpenSSL::SSL OpenSSL::Crypto PROJ::proj spdlog::spdlog Threads::Threads yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(rtls_serve PUBLIC BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
if(RTLS_PCH)
  target_precompile_headers(rtls_serve PRIVATE <nlohmann/json.hpp> <boost/asio/ip/tcp.hpp> <boost/beast/http.hpp>)
endif()
# The demo scenario is compiled in, so that `rtls serve --demo` needs no file at run time.
set(RTLS_DEMO_SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/fire-rescue-demo.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RTLS_DEMO_SCENARIO})
file(READ ${RTLS_DEMO_SCENARIO} RTLS_DEMO_YAML)
file(WRITE ${CMAKE_BINARY_DIR}/demo_scenario.inc.tmp "R\"rtlsyaml(${RTLS_DEMO_YAML})rtlsyaml\"\n")
configure_file(${CMAKE_BINARY_DIR}/demo_scenario.inc.tmp ${CMAKE_BINARY_DIR}/generated/rtls/demo_scenario.inc COPYONLY)
target_include_directories(rtls_serve PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(rtls_serve PRIVATE RTLS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                              RTLS_INSTALL_DATADIR="${CMAKE_INSTALL_PREFIX}/share/uwb-rtls")

add_library(rtls INTERFACE)
target_link_libraries(rtls INTERFACE rtls_engine rtls_calib rtls_sim rtls_track rtls_ranging rtls_eval rtls_io rtls_quality rtls_solve rtls_nlos rtls_report rtls_serve)

file(GLOB_RECURSE app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/rtls/*.cpp)
add_executable(rtls_cli ${app_srcs})
set_target_properties(rtls_cli PROPERTIES OUTPUT_NAME rtls)
target_link_libraries(rtls_cli PRIVATE rtls CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt rtls_warnings)
target_compile_definitions(rtls_cli PRIVATE RTLS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
rtls_pch(rtls_cli <CLI/CLI.hpp> <nlohmann/json.hpp>)

install(DIRECTORY scenarios/ DESTINATION share/uwb-rtls/scenarios)
install(DIRECTORY web/ DESTINATION share/uwb-rtls/web)

if(RTLS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RTLS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
