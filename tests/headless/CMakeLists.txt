# CLI tests: doctest cases that run the real `autorvo` binary and parse what it writes.
file(GLOB CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_cli ${CLI_TESTS})
target_link_libraries(test_cli PRIVATE arvo_test_main arvo_data arvo_eval doctest::doctest)
target_compile_definitions(test_cli PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AUTORVO_CLI="$<TARGET_FILE:autorvo>")
add_dependencies(test_cli autorvo)
# test_render.cpp decodes the rendered PNGs with stb_image (libstb).
if(TARGET arvo_render)
  target_link_libraries(test_cli PRIVATE PkgConfig::STB)
  target_compile_definitions(test_cli PRIVATE AUTORVO_HAVE_RENDERER=1)
endif()
doctest_discover_tests(test_cli TEST_PREFIX "cli/" PROPERTIES ${ARVO_NO_CASE_FAILS} LABELS cli)

# Every scene in scenes/ is a smoke test.
file(GLOB SCENES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenes/*.json)
foreach(scene ${SCENES})
  get_filename_component(stem ${scene} NAME_WE)
  add_test(NAME smoke/${stem}/direct
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:autorvo> -DSCENE=${scene} -DMETHOD=direct
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/${stem}-direct
            -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cmake)
  set_tests_properties(smoke/${stem}/direct PROPERTIES LABELS smoke)
  # Issue 3's done-when per scene (AutoRVO), and the baselines run on every scene. Label
  # "acceptance": the asan test preset leaves them out (minutes under the sanitizers).
  add_test(NAME acceptance/${stem}/autorvo
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:autorvo> -DSCENE=${scene}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/acceptance/${stem}-autorvo
            -DPERTURBATIONS=${CMAKE_CURRENT_SOURCE_DIR}/acceptance-perturbations.txt
            -P ${CMAKE_CURRENT_SOURCE_DIR}/acceptance.cmake)
  set_tests_properties(acceptance/${stem}/autorvo PROPERTIES LABELS acceptance)
  foreach(method cnd orca)
    add_test(NAME acceptance/${stem}/${method}
      COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:autorvo> -DSCENE=${scene} -DMETHOD=${method}
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/acceptance/${stem}-${method}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cmake)
    set_tests_properties(acceptance/${stem}/${method} PROPERTIES LABELS acceptance)
  endforeach()
  if(stem STREQUAL "dense-200")  # the longest scene: started early under ctest -j
    set_tests_properties(acceptance/${stem}/autorvo acceptance/${stem}/cnd PROPERTIES COST 50)
  endif()
endforeach()

# A small sweep through GNU parallel (skipped, exit 77, when `parallel` is not installed).
add_test(NAME cli/sweep-through-gnu-parallel
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep_parallel.sh $<TARGET_FILE:autorvo>
          ${CMAKE_SOURCE_DIR}/scenes/head-on.json ${CMAKE_CURRENT_BINARY_DIR}/sweep-parallel)
set_tests_properties(cli/sweep-through-gnu-parallel PROPERTIES LABELS cli SKIP_RETURN_CODE 77)

# The same rows through a real single-node Slurm the test starts itself (tests/headless/
# private_slurm.sh: munged, slurmctld, slurmd with everything under sweep-slurm/slurm and free
# ports, its processes told apart by that folder, so no lock against suite/through-slurm or other
# tests; stopped at the end), compared with GNU parallel; skipped (exit 77) unless root with
# slurm-wlm, munge and parallel installed.
add_test(NAME cli/sweep-through-slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_slurm.sh $<TARGET_FILE:autorvo> ${CMAKE_SOURCE_DIR}
          ${CMAKE_SOURCE_DIR}/scenes/head-on.json ${CMAKE_CURRENT_BINARY_DIR}/sweep-slurm)
set_tests_properties(cli/sweep-through-slurm PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 300)

# `run --video`: the MP4 decodes to the frames rendered (skipped, exit 77, without ffprobe or GL).
add_test(NAME cli/video-decodes-to-the-frames-rendered
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/video_check.sh $<TARGET_FILE:autorvo>
          ${CMAKE_SOURCE_DIR}/scenes/head-on.json ${CMAKE_CURRENT_BINARY_DIR}/video-check)
set_tests_properties(cli/video-decodes-to-the-frames-rendered PROPERTIES LABELS cli
  SKIP_RETURN_CODE 77)

# The benchmark suite end to end on two generated families (label "suite"), then the same plan
# through GNU parallel (skipped, exit 77, without `parallel`), which needs the first one's results.
add_test(NAME suite/smoke
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/suite_smoke.sh $<TARGET_FILE:autorvo> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/suite-smoke)
add_test(NAME suite/gnu-parallel
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/suite_smoke.sh $<TARGET_FILE:autorvo> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/suite-smoke parallel)
set_tests_properties(suite/smoke PROPERTIES LABELS suite FIXTURES_SETUP suite_smoke)
set_tests_properties(suite/gnu-parallel PROPERTIES LABELS suite FIXTURES_REQUIRED suite_smoke SKIP_RETURN_CODE 77)

# The suite's Slurm path (scripts/slurm-suite.sh) through a private single-node Slurm, as
# cli/sweep-through-slurm does (tests/headless/private_slurm.sh, everything under suite-slurm/slurm,
# so the two run side by side under ctest -j), compared with `suite run --jobs 2` of the same plan;
# skipped (exit 77) unless root with slurm-wlm and munge.
add_test(NAME suite/through-slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/suite_slurm.sh $<TARGET_FILE:autorvo> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/suite-slurm)
set_tests_properties(suite/through-slurm PROPERTIES LABELS suite SKIP_RETURN_CODE 77 TIMEOUT 300)

# scripts/figures end to end on a fast subset (Fig. 3, Fig. 4, Fig. 7 from a quick bench run when
# `autorvo bench` exists); --check fails unless each has a non-blank PNG and a CSV.
add_test(NAME figures/script
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/figures --bin $<TARGET_FILE:autorvo> --only fig3,fig4,fig7
          --quick --check --threads 1 --out ${CMAKE_CURRENT_BINARY_DIR}/figures-script)
set_tests_properties(figures/script PROPERTIES LABELS figures)

# Issue 21's parameter fuzz, a fixed-seed slice (the long run: scripts/param_fuzz, results in
# docs/hardening.md): random parameter values at their range ends and inside, over the suite's
# families; fails on a crash, a non-finite state, any penetration or a kinematic violation.
add_test(NAME cli/param-fuzz-slice
  COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/param_fuzz ${CMAKE_CURRENT_BINARY_DIR}/param-fuzz
          --count 12 --seed 7 --duration 5 --density 2 --cycle --jobs 1 --bin $<TARGET_FILE:autorvo>)
set_tests_properties(cli/param-fuzz-slice PROPERTIES LABELS cli)
