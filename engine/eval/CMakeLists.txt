# arvo_eval, evaluation: run metrics, the Entropy metric and its ensemble simulator, the
# benchmark suite's plan and aggregation. Depends on arvo_core and arvo_data.
find_package(Eigen3 3.4 CONFIG REQUIRED)
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(arvo_eval STATIC ${EVAL_SOURCES})
target_link_libraries(arvo_eval PUBLIC arvo_core arvo_data PRIVATE Eigen3::Eigen Threads::Threads)
