# The `mgtcal` Python package: the extension module _mgtcal (bindings over mgtcal_app_lib and the
# mgtcal_experiment it builds on) and the pure-Python package around it, laid out in
# <build>/python/mgtcal so that PYTHONPATH=<build>/python imports it; setup.py copies the same
# folder into a wheel.
set(MGTCAL_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/mgtcal)
file(GLOB MGTCAL_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(mgtcal_python MODULE ${MGTCAL_PYTHON_SOURCES})
target_link_libraries(mgtcal_python PRIVATE mgtcal_app_lib mgtcal_warnings)
set_target_properties(mgtcal_python PROPERTIES OUTPUT_NAME _mgtcal LIBRARY_OUTPUT_DIRECTORY ${MGTCAL_PYTHON_PACKAGE_DIR})
file(GLOB MGTCAL_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mgtcal/*.py)
foreach(file ${MGTCAL_PYTHON_FILES})
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${MGTCAL_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()
