# Script mode, run after a test executable that holds several test files links: one CTest entry
# per TEST_CASE named PREFIX/<unit>/<test case> (<unit>: test_<unit>.cpp), as one executable per
# file had. Each entry runs `EXE --test-case=NAME --source-file=*test_<unit>.cpp`.
# In: EXE, PREFIX, UNITS ("|"-separated), LABEL, COSTS ("unit=cost|..."), WORKING_DIR, CTEST_FILE.
string(REPLACE "|" ";" units "${UNITS}")
string(REPLACE "|" ";" costs "${COSTS}")
set(script "")
# Bracket-quote arguments with special characters (doctest's own discovery does the same).
function(quoted out value)
  if(value MATCHES "[^-./:a-zA-Z0-9_]")
    set(${out} "[==[${value}]==]" PARENT_SCOPE)
  else()
    set(${out} "${value}" PARENT_SCOPE)
  endif()
endfunction()
foreach(unit ${units})
  set(filter "--source-file=*/test_${unit}.cpp")
  execute_process(COMMAND "${EXE}" ${filter} --list-test-cases --no-version
    OUTPUT_VARIABLE output RESULT_VARIABLE rc WORKING_DIRECTORY "${WORKING_DIR}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${EXE} ${filter} --list-test-cases failed (${rc}):\n${output}")
  endif()
  set(cost 0)
  foreach(c ${costs})
    if(c MATCHES "^${unit}=([0-9]+)$")
      set(cost ${CMAKE_MATCH_1})
    endif()
  endforeach()
  # A ';' in a case name would split it as a CMake list: carry it as a placeholder, then name
  # the test with ',' and match it with doctest's one-character wildcard.
  string(REPLACE ";" "<semicolon>" output "${output}")
  string(REPLACE "\n" ";" lines "${output}")
  foreach(line ${lines})
    if(line STREQUAL "" OR line MATCHES "^=+$" OR line MATCHES "^\\[doctest\\] ")
      continue()
    endif()
    string(REPLACE "," "\\," case_arg "${line}")
    string(REPLACE "<semicolon>" "?" case_arg "${case_arg}")
    string(REPLACE "<semicolon>" "," line "${line}")
    quoted(name "${PREFIX}/${unit}/${line}")
    quoted(arg "--test-case=${case_arg}")
    quoted(exe "${EXE}")
    quoted(dir "${WORKING_DIR}")
    string(APPEND script "add_test(${name} ${exe} ${arg} ${filter})\n")
    string(APPEND script "set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${dir} "
                         "LABELS ${LABEL} COST ${cost} "
                         "FAIL_REGULAR_EXPRESSION [==[test cases: +0 [|]]==])\n")
  endforeach()
endforeach()
file(WRITE "${CTEST_FILE}" "${script}")
