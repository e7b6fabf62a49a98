# engine/ in layers, each its own library (docs/architecture.md): core <- data <- eval; the
# renderer draws a RenderScene built from core types. No GL, GLFW or ImGui outside render/.
add_subdirectory(core)
add_subdirectory(data)
add_subdirectory(eval)
if(AUTORVO_BUILD_RENDERER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
