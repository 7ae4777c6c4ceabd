// One sensor's plain x,y,z CSV (app/plain_csv.hpp): any file reads or is refused with a
// DatasetError, with the default three columns and with columns chosen by header name and by
// position (calibrate --columns x,2,4).
#include <string>

#include "app/plain_csv.hpp"
#include "core/dataset_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = mgtcal::fuzz::scratch_dir() / "readings.csv";
  mgtcal::fuzz::write_bytes(file, std::string(reinterpret_cast<const char*>(data), size));
  try {
    mgtcal::app::read_plain_xyz(file);
  } catch (const mgtcal::DatasetError&) {}
  try {
    mgtcal::app::read_plain_readings(file, {"x", "2", "4"});
  } catch (const mgtcal::DatasetError&) {}
  return 0;
}
