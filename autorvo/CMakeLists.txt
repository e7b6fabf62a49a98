# Navigation methods (AutoRVO, CND, ORCA, direct): no GL, GLFW or ImGui.
file(GLOB METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(arvo_methods STATIC ${METHOD_SOURCES})
target_include_directories(arvo_methods PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(arvo_methods PUBLIC arvo_engine)
