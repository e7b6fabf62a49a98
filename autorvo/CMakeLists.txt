# Navigation methods (AutoRVO, CND, ORCA, direct): no GL, GLFW or ImGui.
file(GLOB METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER METHOD_SOURCES EXCLUDE REGEX "/inspection_overlay\\.cpp$")
add_library(arvo_methods STATIC ${METHOD_SOURCES})
target_include_directories(arvo_methods PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(arvo_methods PUBLIC arvo_core)

# Inspection -> renderer overlay primitives (GUI inspector, headless --overlay fans,samples,
# figures). Uses only the plain-data RenderScene of arvo_render, never a GL call, so it links
# into GL-free tests as well as the OSMesa and GLFW binaries.
if(TARGET arvo_render)
  add_library(arvo_inspection_overlay STATIC ${CMAKE_CURRENT_SOURCE_DIR}/inspection_overlay.cpp)
  target_link_libraries(arvo_inspection_overlay PUBLIC arvo_methods arvo_render)
endif()
