# The `autorvo` command-line tool.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# `suite report`'s plot script, embedded so the binary runs from anywhere (re-embedded on edit).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/suite_plot.py)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/suite_plot.py SUITE_PLOT_PY)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/suite_plot_script.cpp
  CONTENT "// Generated from headless/suite_plot.py. Do not edit.\nnamespace arvo::cli {\nextern const char* const kSuitePlotScript;\nconst char* const kSuitePlotScript = R\"suite_plot_py(@SUITE_PLOT_PY@)suite_plot_py\";\n}\n" @ONLY)
# `evaluate --diagnose`'s plot script, embedded the same way.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/diagnose_plot.py)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/diagnose_plot.py DIAGNOSE_PLOT_PY)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/diagnose_plot_script.cpp
  CONTENT "// Generated from headless/diagnose_plot.py. Do not edit.\nnamespace arvo::cli {\nextern const char* const kDiagnosePlotScript;\nconst char* const kDiagnosePlotScript = R\"diagnose_plot_py(@DIAGNOSE_PLOT_PY@)diagnose_plot_py\";\n}\n" @ONLY)
add_executable(autorvo ${CLI_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/suite_plot_script.cpp
               ${CMAKE_CURRENT_BINARY_DIR}/diagnose_plot_script.cpp)
target_link_libraries(autorvo PRIVATE arvo_methods arvo_data arvo_eval)

# Off-screen frames: the renderer's gl* calls resolve to libOSMesa. Never add OpenGL::GL or glfw
# here: a libGL/libOpenGL ahead of libOSMesa turns every gl* call into a no-op (build-stack.md P2).
if(TARGET arvo_render)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  target_link_libraries(autorvo PRIVATE arvo_inspection_overlay arvo_render PkgConfig::OSMESA PkgConfig::STB Threads::Threads)
  target_compile_definitions(autorvo PRIVATE AUTORVO_HAVE_RENDERER=1)
endif()

# `autorvo calibrate`: NLopt's derivative-free optimisers (Debian libnlopt-dev).
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
target_link_libraries(autorvo PRIVATE PkgConfig::NLOPT)
