find_package(doctest CONFIG REQUIRED)
include(doctest)

add_library(arvo_test_main OBJECT main.cpp)
target_link_libraries(arvo_test_main PUBLIC doctest::doctest)

# tests/engine mirrors engine/, tests/autorvo mirrors autorvo/.
file(GLOB ENGINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp)
add_executable(test_engine ${ENGINE_TESTS})
target_link_libraries(test_engine PRIVATE arvo_test_main arvo_engine arvo_methods doctest::doctest)
target_compile_definitions(test_engine PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
doctest_discover_tests(test_engine TEST_PREFIX "engine/")

file(GLOB METHOD_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/autorvo/*.cpp)
if(METHOD_TESTS)
  add_executable(test_autorvo ${METHOD_TESTS})
  target_link_libraries(test_autorvo PRIVATE arvo_test_main arvo_engine arvo_methods doctest::doctest)
  target_compile_definitions(test_autorvo PRIVATE AUTORVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  doctest_discover_tests(test_autorvo TEST_PREFIX "autorvo/")
endif()

if(AUTORVO_BUILD_HEADLESS)
  add_subdirectory(headless)
endif()
