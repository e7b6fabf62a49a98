find_package(doctest CONFIG REQUIRED)
include(doctest)

# A filter that selects no case passes in doctest ("test cases: 0"): every CTest entry made from a
# TEST_CASE fails then, so a name CTest cannot carry (a ';' splits a CMake list) shows up.
set(ARVO_NO_CASE_FAILS FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")

add_library(arvo_test_main OBJECT main.cpp)
target_link_libraries(arvo_test_main PUBLIC doctest::doctest)

# One test executable per folder (fewer links: CI builds two presets), one CTest entry per
# TEST_CASE named <folder>/<unit>/<case> for tests/<folder>/test_<unit>.cpp (discover_per_file.cmake).
# UNITS_COST: "unit=cost" pairs; long tests start first under ctest -j when there are no timings
# yet (a clean build). Every CTest entry has one label: unit, hardening, soak, cli, smoke,
# acceptance, suite, figures or gui-e2e. The asan test preset runs unit and hardening; the default
# preset runs them all.
function(arvo_unit_test_executable target prefix)
  cmake_parse_arguments(ARG "" "" "FILES;LIBS;COSTS" ${ARGN})
  add_executable(${target} ${ARG_FILES})
  target_link_libraries(${target} PRIVATE arvo_test_main ${ARG_LIBS} doctest::doctest)
  target_compile_definitions(${target} PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set(units "")
  foreach(file ${ARG_FILES})
    get_filename_component(stem ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" unit ${stem})
    list(APPEND units ${unit})
  endforeach()
  string(REPLACE ";" "|" units "${units}")
  string(REPLACE ";" "|" costs "${ARG_COSTS}")
  set(ctest_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_tests.cmake")
  add_custom_command(TARGET ${target} POST_BUILD
    BYPRODUCTS "${ctest_file}"
    COMMAND "${CMAKE_COMMAND}" -D "EXE=$<TARGET_FILE:${target}>" -D "PREFIX=${prefix}"
            -D "UNITS=${units}" -D "LABEL=unit" -D "COSTS=${costs}"
            -D "WORKING_DIR=${CMAKE_CURRENT_BINARY_DIR}" -D "CTEST_FILE=${ctest_file}"
            -P "${CMAKE_SOURCE_DIR}/tests/discover_per_file.cmake"
    VERBATIM)
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_include.cmake")
  file(WRITE "${include_file}"
    "if(EXISTS \"${ctest_file}\")\n  include(\"${ctest_file}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
  set_property(GLOBAL APPEND PROPERTY ARVO_UNIT_AND_HARDENING_TARGETS ${target})
endfunction()

# tests/engine mirrors engine/'s layers (core/, data/, eval/): one executable for all three.
foreach(dir engine autorvo)
  file(GLOB_RECURSE TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  arvo_unit_test_executable(test_${dir} ${dir} FILES ${TEST_FILES}
    LIBS arvo_methods arvo_data arvo_eval COSTS scene_generator=100)
endforeach()

# The include rules of docs/architecture.md hold for the tree, and the check catches a breach
# (tests/architecture/breach: a core file including data/, a method including a GL header).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME architecture/layers COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/scripts/check_layers
         ${CMAKE_SOURCE_DIR})
add_test(NAME architecture/layers-catch-a-breach
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/scripts/check_layers
                 ${CMAKE_CURRENT_SOURCE_DIR}/architecture/breach)
set_tests_properties(architecture/layers PROPERTIES LABELS unit)
set_tests_properties(architecture/layers-catch-a-breach PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "engine/core/reaches_up.cpp:2: engine/core/ may not include engine/data/.*autorvo/draws.cpp:2: autorvo/ may not include GL")

if(AUTORVO_BUILD_HEADLESS)
  add_subdirectory(headless)
endif()

# Hardening: corpora, fuzz regressions, kill tests, determinism, soak (tests/hardening/).
add_subdirectory(hardening)

# tests/gui: the editor's model without a window (test_gui_*), and the end-to-end run of
# autorvo-gui under Xvfb driven by xdotool (skipped, with the reason, without Xvfb/xdotool).
if(TARGET arvo_gui_model)
  add_subdirectory(gui)
endif()

# The targets of the unit and hardening labels, all the asan build preset builds (its test preset
# runs only those labels; the default preset builds and runs everything).
get_property(unit_and_hardening GLOBAL PROPERTY ARVO_UNIT_AND_HARDENING_TARGETS)
add_custom_target(unit-and-hardening)
add_dependencies(unit-and-hardening ${unit_and_hardening})
