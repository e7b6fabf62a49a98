# arvo_render: the OpenGL 3.3 core renderer shared by the headless tool, figures and the GUI.
# No windowing code and no GL library on purpose: gl* calls stay unresolved here and the
# executable links the library that matches its context (libOSMesa only for `autorvo`, see
# docs/rendering.md; libOpenGL for a GLFW window). Linking both into one binary breaks OSMesa.
# GLOBAL: headless/ and tests/ link the same stb target (stb_image_write, stb_image).
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
add_library(arvo_render STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/render_scene.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/renderer.cpp)
target_link_libraries(arvo_render PUBLIC arvo_core PRIVATE PkgConfig::STB)
