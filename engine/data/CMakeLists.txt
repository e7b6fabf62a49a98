# arvo_data, data in and out: the SDD / CITR / DUT importers, tracks, trajectory CSV (.gz),
# parameter files and the scene generator. Depends on arvo_core only.
find_package(ZLIB REQUIRED)  # trajectories.csv.gz (gzip.cpp)
file(GLOB DATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(arvo_data STATIC ${DATA_SOURCES})
target_link_libraries(arvo_data PUBLIC arvo_core PRIVATE ZLIB::ZLIB)
