# Simulation core: no GL, GLFW or ImGui.
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# Built-in agent types: assets/types/*.json embedded as strings (the binary runs from anywhere).
file(GLOB AUTORVO_TYPE_ASSETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/assets/types/*.json)
set(EMBED_OUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_assets.cpp)
add_custom_command(OUTPUT ${EMBED_OUT}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBED_OUT} "-DFILES=${AUTORVO_TYPE_ASSETS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${AUTORVO_TYPE_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding agent-type assets" VERBATIM)

find_package(Eigen3 3.4 CONFIG REQUIRED)
add_library(arvo_engine STATIC ${ENGINE_SOURCES} ${EMBED_OUT})
target_include_directories(arvo_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(arvo_engine PUBLIC box2d::box2d nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto Threads::Threads Eigen3::Eigen)
target_compile_definitions(arvo_engine PRIVATE
  AUTORVO_VERSION="${AUTORVO_GIT_DESCRIBE}" AUTORVO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

if(AUTORVO_BUILD_RENDERER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
