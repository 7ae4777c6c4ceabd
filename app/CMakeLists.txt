# mgtcal_app_lib: the runner, scenario files, scoring and the command implementations.
# mgtcal: the command-line program (main.cpp only dispatches).
file(GLOB MGTCAL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM MGTCAL_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(mgtcal_app_lib ${MGTCAL_APP_SOURCES})
target_link_libraries(mgtcal_app_lib
  PUBLIC mgtcal_estimators mgtcal_sim CLI11::CLI11 yaml-cpp TBB::tbb
  PRIVATE mgtcal_warnings)
target_compile_definitions(mgtcal_app_lib PUBLIC MGTCAL_VERSION="${PROJECT_VERSION}")

add_executable(mgtcal main.cpp)
target_link_libraries(mgtcal PRIVATE mgtcal_app_lib mgtcal_warnings)
