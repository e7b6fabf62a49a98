# The `autorvo` command-line tool.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(autorvo ${CLI_SOURCES})
target_link_libraries(autorvo PRIVATE arvo_methods arvo_engine)
target_compile_definitions(autorvo PRIVATE AUTORVO_VERSION="${AUTORVO_GIT_DESCRIBE}"
  AUTORVO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
