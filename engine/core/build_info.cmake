# Run at every build (target arvo_build_info): writes OUT from IN with the current
# `git describe`, so run metadata names the commit that was built, not the one last configured.
# configure_file rewrites OUT only when its text changes: an unchanged commit recompiles nothing.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE AUTORVO_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT AUTORVO_GIT_DESCRIBE)
  set(AUTORVO_GIT_DESCRIBE "${FALLBACK}")
endif()
configure_file(${IN} ${OUT} @ONLY)
