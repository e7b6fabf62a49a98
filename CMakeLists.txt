cmake_minimum_required(VERSION 3.25)
project(autorvo VERSION 0.1.0 LANGUAGES C CXX)

option(AUTORVO_BUILD_GUI "Build the Dear ImGui + GLFW editor (gui/)" ON)
option(AUTORVO_BUILD_HEADLESS "Build the autorvo command-line tool (headless/)" ON)
option(AUTORVO_BUILD_RENDERER "Build the OpenGL renderer (engine/render)" ON)
option(AUTORVO_BUILD_TESTS "Build the doctest suites and CTest entries" ON)
option(AUTORVO_BUILD_BENCHMARKS "Build Google Benchmark targets" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Reproducible floating point: no fused multiply-add contraction, no fast-math.
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-fast-math)

option(AUTORVO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(AUTORVO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets in fuzz/ (clang only): every library gets coverage instrumentation.
option(AUTORVO_BUILD_FUZZERS "Build the libFuzzer targets (fuzz/, needs clang)" OFF)
if(AUTORVO_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(box2d 2.4 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

# Version string for run metadata.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE AUTORVO_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT AUTORVO_GIT_DESCRIBE)
  set(AUTORVO_GIT_DESCRIBE "${PROJECT_VERSION}")
endif()

add_subdirectory(engine)
add_subdirectory(autorvo)
if(AUTORVO_BUILD_HEADLESS)
  add_subdirectory(headless)
endif()
if(AUTORVO_BUILD_GUI)
  add_subdirectory(gui)
endif()
if(AUTORVO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(AUTORVO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(AUTORVO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
