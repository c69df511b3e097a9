cmake_minimum_required(VERSION 3.25)
project(Relievo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RELIEVO_WERROR "Treat warnings as errors (CI builds)" OFF)
option(RELIEVO_BUILD_TESTS "Build the Qt Test suites" ON)
option(RELIEVO_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RELIEVO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/test --sanitize)" OFF)
option(RELIEVO_BUILD_FUZZERS "Build core and the libFuzzer harnesses in fuzz/ only (clang; scripts/test)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings apply to our own targets only (generated glad code is compiled without them).
add_library(relievo_warnings INTERFACE)
target_compile_options(relievo_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(RELIEVO_WERROR)
  target_compile_options(relievo_warnings INTERFACE -Werror)
endif()

find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# Debian's OpenImageIO CMake package names an OpenCV include folder that is not installed;
# pkg-config describes the same library without it.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Light-probe building (issue 12): HDR merge and response recovery (photo), feature matching
# for two-view alignment (features2d, calib3d).
# Debian's per-module packages (libopencv-photo-dev ...) ship neither a CMake package nor a
# pkg-config file (libopencv-dev does, with every module): an imported target of our own.
find_path(RELIEVO_OPENCV_INCLUDE opencv2/photo.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(relievo_opencv INTERFACE)
target_include_directories(relievo_opencv SYSTEM INTERFACE ${RELIEVO_OPENCV_INCLUDE})
foreach(module core imgproc photo features2d calib3d flann)
  find_library(RELIEVO_OPENCV_${module} opencv_${module} REQUIRED)
  target_link_libraries(relievo_opencv INTERFACE ${RELIEVO_OPENCV_${module}})
endforeach()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(Qt6 REQUIRED COMPONENTS Core Gui Test Widgets OpenGLWidgets Concurrent Svg)

# Every target, third-party glue included, so that no frame of ours runs uninstrumented.
if(RELIEVO_SANITIZE OR RELIEVO_BUILD_FUZZERS)
  set(RELIEVO_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  if(RELIEVO_BUILD_FUZZERS)
    # libFuzzer's coverage in every object; its main() only in the harnesses (fuzz/CMakeLists.txt).
    list(APPEND RELIEVO_SANITIZERS -fsanitize=fuzzer-no-link)
  endif()
  add_compile_options(${RELIEVO_SANITIZERS})
  # Tests that cannot run under a sanitizer (an address-space limit leaves no room for its
  # shadow memory) say so with QSKIP and this reason.
  add_compile_definitions(RELIEVO_SANITIZED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Glad.cmake)
include(cmake/EmbedShaders.cmake)

add_subdirectory(core)
if(RELIEVO_BUILD_FUZZERS)
  # The fuzz build (build/fuzz) needs only core: its tests replay the corpus and regressions.
  enable_testing()
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(render)
add_subdirectory(ui)
add_subdirectory(app)

if(RELIEVO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()
if(RELIEVO_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(benchmarks)
endif()
