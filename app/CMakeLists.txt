# mgtcal_app_lib: the command implementations (cmd_*.cpp, run_command) and the tools for calibrating
# one's own recording (plain readings, calibrate's inputs and report, apply), which the Python
# module shares; built on mgtcal_experiment.
# mgtcal: the command-line program (main.cpp only dispatches).
file(GLOB MGTCAL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM MGTCAL_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(mgtcal_app_lib ${MGTCAL_APP_SOURCES})
target_link_libraries(mgtcal_app_lib
  PUBLIC mgtcal_experiment mgtcal_estimators mgtcal_sim CLI11::CLI11
  PRIVATE mgtcal_warnings)
# `mgtcal report` runs the report script of the source tree it was built from.
target_compile_definitions(mgtcal_app_lib PRIVATE MGTCAL_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/report.py")

add_executable(mgtcal main.cpp)
target_link_libraries(mgtcal PRIVATE mgtcal_app_lib mgtcal_warnings)
mgtcal_link_allocator(mgtcal)
