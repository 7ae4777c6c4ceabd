# Sources are listed by glob so that each stage can add files without touching this list.
file(GLOB_RECURSE MGTCAL_ESTIMATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mgtcal_estimators ${MGTCAL_ESTIMATOR_SOURCES})
target_link_libraries(mgtcal_estimators
  PUBLIC mgtcal_core Ceres::ceres NLopt::nlopt
  PRIVATE mgtcal_warnings)
