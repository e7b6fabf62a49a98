# The `autorvo` command-line tool.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(autorvo ${CLI_SOURCES})
target_link_libraries(autorvo PRIVATE arvo_methods arvo_engine)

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
