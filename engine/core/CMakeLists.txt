# arvo_core, the simulation core: world, geometry, kinematics, spatial index, roadmap, contact
# check, scene loading and the parameter table. Depends on no other engine layer (docs/architecture.md).
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# Built-in agent types: assets/types/*.json embedded as strings (the binary runs from anywhere).
file(GLOB AUTORVO_TYPE_ASSETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/assets/types/*.json)
set(EMBED_OUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_assets.cpp)
add_custom_command(OUTPUT ${EMBED_OUT}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBED_OUT} "-DFILES=${AUTORVO_TYPE_ASSETS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${AUTORVO_TYPE_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding agent-type assets" VERBATIM)

# Version and build type in one generated file, refreshed at every build (build_info.cmake
# rewrites it only when the commit or the build type changes).
set(BUILD_INFO_OUT ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
# The same script at configure time, so the file exists before the first build.
set(SRC ${CMAKE_SOURCE_DIR})
set(FALLBACK ${PROJECT_VERSION})
set(IN ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cpp.in)
set(OUT ${BUILD_INFO_OUT})
include(${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake)
unset(SRC)
unset(FALLBACK)
unset(IN)
unset(OUT)
add_custom_target(arvo_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DFALLBACK=${PROJECT_VERSION}
          -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/build_info.cpp.in -DOUT=${BUILD_INFO_OUT}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${BUILD_INFO_OUT}
  COMMENT "Refreshing the build's version string" VERBATIM)

add_library(arvo_core STATIC ${CORE_SOURCES} ${EMBED_OUT} ${BUILD_INFO_OUT})
target_include_directories(arvo_core PUBLIC ${CMAKE_SOURCE_DIR})
add_dependencies(arvo_core arvo_build_info)
target_link_libraries(arvo_core PUBLIC box2d::box2d nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto Threads::Threads)
