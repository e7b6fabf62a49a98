# The interactive scene editor autorvo-gui (Dear ImGui 1.86 + GLFW, docs/gui.md).
#
# arvo_gui_model: document model, edit commands, undo/redo, simulation session, CLI-command
# generation, the RenderScene builder and the monkey test's identity check. No GL, GLFW or ImGui, so tests/gui links it without a
# window. autorvo-gui: the window, built only when GLFW, Dear ImGui and OpenGL are installed.
# Its gl* calls resolve to libOpenGL (glvnd) through OpenGL::GL; it never links OSMesa
# (build-stack.md §4: the two in one binary break each other).
if(NOT TARGET arvo_render)
  message(STATUS "autorvo-gui: skipped (needs the renderer, AUTORVO_BUILD_RENDERER=ON)")
  return()
endif()

add_library(arvo_gui_model STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/editor_model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/generator_form.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/monkey_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/run_export.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/simulation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scene_view.cpp)
target_link_libraries(arvo_gui_model PUBLIC arvo_inspection_overlay arvo_methods arvo_data arvo_eval)

find_package(glfw3 3.3 CONFIG QUIET)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL QUIET)
pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
if(NOT glfw3_FOUND OR NOT OpenGL_FOUND OR NOT IMGUI_FOUND)
  message(STATUS "autorvo-gui: skipped (needs libglfw3-dev, libimgui-dev and libgl-dev, "
    "see scripts/packages.txt); arvo_gui_model and its tests still build")
  return()
endif()

add_executable(autorvo-gui ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/app.cpp)
target_link_libraries(autorvo-gui PRIVATE arvo_gui_model arvo_render PkgConfig::IMGUI
  PkgConfig::STB glfw OpenGL::GL ${CMAKE_DL_LIBS})
