# libFuzzer targets (clang only). The top-level CMakeLists adds -fsanitize=fuzzer-no-link to every
# target when AUTORVO_BUILD_FUZZERS is on, so the code is coverage-instrumented; combine with
# AUTORVO_SANITIZE=ON for ASan + UBSan. Run them with scripts/fuzz.
#
# The targets link their own copy of the engine sources they reach (the loaders, importers and the
# world they build), not the arvo_core / arvo_data / arvo_eval libraries: that skips compiling the Eigen-heavy Entropy metric and the
# Box2D checker with instrumentation. Method parameters are not registered (no arvo_methods): the
# scene fuzzer sees the engine's parameter table only.
set(FUZZ_ENGINE_SOURCES)
foreach(unit core/geometry data/import_citr data/import_dut data/import_sdd core/io core/kinematics
             core/params core/scene core/spatial_index data/tracks data/trajectory_csv data/gzip
             core/world)
  list(APPEND FUZZ_ENGINE_SOURCES ${CMAKE_SOURCE_DIR}/engine/${unit}.cpp)
endforeach()
file(GLOB FUZZ_TYPE_ASSETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/assets/types/*.json)
set(FUZZ_EMBED_OUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_assets.cpp)
add_custom_command(OUTPUT ${FUZZ_EMBED_OUT}
  COMMAND ${CMAKE_COMMAND} -DOUT=${FUZZ_EMBED_OUT} "-DFILES=${FUZZ_TYPE_ASSETS}"
          -P ${CMAKE_SOURCE_DIR}/engine/core/embed_assets.cmake
  DEPENDS ${FUZZ_TYPE_ASSETS} ${CMAKE_SOURCE_DIR}/engine/core/embed_assets.cmake VERBATIM)
add_library(arvo_fuzz_engine STATIC ${FUZZ_ENGINE_SOURCES} ${FUZZ_EMBED_OUT})
target_include_directories(arvo_fuzz_engine PUBLIC ${CMAKE_SOURCE_DIR})
find_package(ZLIB REQUIRED)
target_link_libraries(arvo_fuzz_engine PUBLIC nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto
  Threads::Threads ZLIB::ZLIB)
target_compile_definitions(arvo_fuzz_engine PRIVATE AUTORVO_VERSION="fuzz" AUTORVO_BUILD_TYPE="fuzz")

foreach(target fuzz_scene fuzz_trajectory_csv fuzz_import_sdd fuzz_import_citr fuzz_import_dut)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE arvo_fuzz_engine)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
