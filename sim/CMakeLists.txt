file(GLOB_RECURSE MGTCAL_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mgtcal_sim ${MGTCAL_SIM_SOURCES})
target_include_directories(mgtcal_sim PUBLIC ${GeographicLib_INCLUDE_DIRS} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(mgtcal_sim
  PUBLIC mgtcal_core ${GeographicLib_LIBRARIES}
  PRIVATE mgtcal_warnings)
target_compile_definitions(mgtcal_sim PUBLIC MGTCAL_DATA_DIR="${MGTCAL_DATA_DIR}")
