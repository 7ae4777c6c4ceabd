// The JSON readers: a calibration (mgtcal apply) and a truth (truth.json). Text that is not
// JSON is the parser's to refuse; any JSON value reads or is refused with a DatasetError.
#include <string>

#include <nlohmann/json.hpp>

#include "core/dataset_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    mgtcal::calibration_from_json(j);
  } catch (const mgtcal::DatasetError&) {
  }
  try {
    mgtcal::truth_from_json(j);
  } catch (const mgtcal::DatasetError&) {
  }
  return 0;
}
