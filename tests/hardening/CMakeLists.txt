# Hardening (issue 8): bad-input corpora, fuzz regressions, kills mid-write, determinism, soak.
# Labels: "soak" (the 10^6 agent-steps test; the asan test preset excludes it), "hardening" (the
# rest). One label each: doctest_discover_tests splits a quoted list into separate properties.

# The fuzz harnesses of fuzz/ compiled under their own entry names: regressions and kept corpora
# replay through exactly the code libFuzzer ran.
set(HARNESS_SOURCES)
foreach(h scene trajectory_csv import_sdd import_citr import_dut)
  set(src ${CMAKE_SOURCE_DIR}/fuzz/fuzz_${h}.cpp)
  set_source_files_properties(${src} PROPERTIES COMPILE_DEFINITIONS AUTORVO_FUZZ_ENTRY=fuzz_${h}_entry)
  list(APPEND HARNESS_SOURCES ${src})
endforeach()

add_executable(test_hardening test_inputs.cpp test_fuzz_regressions.cpp test_kill.cpp ${HARNESS_SOURCES})
target_link_libraries(test_hardening PRIVATE arvo_test_main arvo_methods arvo_data arvo_eval doctest::doctest)
target_compile_definitions(test_hardening PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
doctest_discover_tests(test_hardening TEST_PREFIX "hardening/" PROPERTIES ${ARVO_NO_CASE_FAILS} LABELS hardening)
set_property(GLOBAL APPEND PROPERTY ARVO_UNIT_AND_HARDENING_TARGETS test_hardening)

add_executable(test_hardening_soak test_soak.cpp)
target_link_libraries(test_hardening_soak PRIVATE arvo_test_main arvo_methods arvo_data arvo_eval doctest::doctest)
target_compile_definitions(test_hardening_soak PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# COST: started first under ctest -j (the longest single test; a clean build has no timings yet).
doctest_discover_tests(test_hardening_soak TEST_PREFIX "hardening/" PROPERTIES ${ARVO_NO_CASE_FAILS} LABELS soak
  TIMEOUT 3600 COST 1000)

if(AUTORVO_BUILD_HEADLESS)
  add_executable(test_hardening_cli test_cli_inputs.cpp test_determinism.cpp test_cli_kill.cpp)
  target_link_libraries(test_hardening_cli PRIVATE arvo_test_main arvo_data arvo_eval doctest::doctest)
  target_compile_definitions(test_hardening_cli PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    AUTORVO_CLI="$<TARGET_FILE:autorvo>")
  add_dependencies(test_hardening_cli autorvo)
  doctest_discover_tests(test_hardening_cli TEST_PREFIX "hardening/cli/" PROPERTIES ${ARVO_NO_CASE_FAILS} LABELS hardening)
  set_property(GLOBAL APPEND PROPERTY ARVO_UNIT_AND_HARDENING_TARGETS test_hardening_cli)
endif()
