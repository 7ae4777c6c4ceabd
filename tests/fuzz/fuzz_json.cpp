// The JSON readers: a calibration (mgtcal apply) and a truth (truth.json), through the parser that
// every JSON input goes through (parse_json: syntax, range, keys given twice). Any text parses or
// is refused with a DatasetError, and any JSON value reads or is refused with one.
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/dataset_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;
  try {
    j = mgtcal::parse_json(std::string_view(reinterpret_cast<const char*>(data), size), "input");
  } catch (const mgtcal::DatasetError&) {
    return 0;
  }
  try {
    mgtcal::calibration_from_json(j);
  } catch (const mgtcal::DatasetError&) {}
  try {
    mgtcal::truth_from_json(j);
  } catch (const mgtcal::DatasetError&) {}
  return 0;
}
