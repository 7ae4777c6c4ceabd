add_library(mgtcal_core
  frames.cpp
  intrinsic.cpp
  text.cpp
  dataset.cpp
  tensor.cpp
  dataset_io.cpp
  file_write.cpp
  input_file.cpp
)
target_include_directories(mgtcal_core PUBLIC ${MGTCAL_SOURCE_ROOT})
target_link_libraries(mgtcal_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp mgtcal_warnings)
