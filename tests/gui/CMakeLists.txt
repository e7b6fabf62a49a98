file(GLOB GUI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER GUI_TESTS EXCLUDE REGEX "/test_gui_e2e\\.cpp$")
arvo_unit_test_executable(test_gui gui FILES ${GUI_TESTS} LIBS arvo_gui_model)
# test_run_export.cpp compares File > Export run with `autorvo run` of the same steps.
if(TARGET autorvo)
  target_compile_definitions(test_gui PRIVATE AUTORVO_CLI="$<TARGET_FILE:autorvo>")
  add_dependencies(test_gui autorvo)
endif()

if(TARGET autorvo-gui)
  add_executable(test_gui_e2e ${CMAKE_CURRENT_SOURCE_DIR}/test_gui_e2e.cpp)
  target_link_libraries(test_gui_e2e PRIVATE arvo_test_main arvo_methods arvo_data arvo_eval doctest::doctest PkgConfig::STB)
  target_compile_definitions(test_gui_e2e PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    AUTORVO_GUI="$<TARGET_FILE:autorvo-gui>")
  add_dependencies(test_gui_e2e autorvo-gui)
  if(AUTORVO_SANITIZE)
    # The GL driver (swrast_dri.so) is dlclose'd before LeakSanitizer symbolises its exit-time
    # allocations, so no suppression can name them; ASan's other checks stay on. The editor
    # logic runs under LeakSanitizer in test_gui (tests/gui/test_editor_model.cpp).
    doctest_discover_tests(test_gui_e2e TEST_PREFIX "gui/e2e/"
      PROPERTIES ${ARVO_NO_CASE_FAILS} LABELS gui-e2e ENVIRONMENT "LSAN_OPTIONS=detect_leaks=0")
  else()
    doctest_discover_tests(test_gui_e2e TEST_PREFIX "gui/e2e/" PROPERTIES ${ARVO_NO_CASE_FAILS} LABELS gui-e2e)
  endif()
endif()
