find_package(doctest CONFIG REQUIRED)
include(doctest)

add_library(arvo_test_main OBJECT main.cpp)
target_link_libraries(arvo_test_main PUBLIC doctest::doctest)

# tests/engine mirrors engine/, tests/autorvo mirrors autorvo/: one executable per test file
# (tests/engine/test_geometry.cpp -> test_engine_geometry), one CTest entry per TEST_CASE.
# Every CTest entry has one label: unit, hardening, soak, cli, smoke, acceptance, suite, figures
# or gui-e2e. The asan test preset runs unit and hardening; the default preset runs them all.
foreach(dir engine autorvo)
  file(GLOB TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(file ${TEST_FILES})
    get_filename_component(stem ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" unit ${stem})
    set(target test_${dir}_${unit})
    add_executable(${target} ${file})
    target_link_libraries(${target} PRIVATE arvo_test_main arvo_methods arvo_engine doctest::doctest)
    target_compile_definitions(${target} PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    # Long tests first under ctest -j when there are no timings yet (a clean build).
    set(cost 0)
    if(unit STREQUAL "scene_generator")
      set(cost 100)
    endif()
    doctest_discover_tests(${target} TEST_PREFIX "${dir}/${unit}/" PROPERTIES LABELS unit COST ${cost})
    set_property(GLOBAL APPEND PROPERTY ARVO_UNIT_AND_HARDENING_TARGETS ${target})
  endforeach()
endforeach()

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
