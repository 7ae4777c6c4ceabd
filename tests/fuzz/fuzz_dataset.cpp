// Dataset folders: the input is dataset.yaml, then after a line "----" the file intrinsic.csv,
// then after another the file truth.json. Any folder reads or is refused with a DatasetError.
#include <string>

#include "core/dataset_io.hpp"
#include "fuzz_input.hpp"

namespace {

/// The part of `text` between the `index`-th and the next separator line.
std::string part(const std::string& text, int index) {
  const std::string separator = "\n----\n";
  std::size_t begin = 0;
  for (int i = 0; i < index; ++i) {
    begin = text.find(separator, begin);
    if (begin == std::string::npos) return {};
    begin += separator.size();
  }
  const std::size_t end = text.find(separator, begin);
  return text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto& dir = mgtcal::fuzz::scratch_dir();
  mgtcal::fuzz::write_bytes(dir / "dataset.yaml", part(text, 0));
  mgtcal::fuzz::write_bytes(dir / "intrinsic.csv", part(text, 1));
  mgtcal::fuzz::write_bytes(dir / "truth.json", part(text, 2));
  try {
    mgtcal::read_dataset(dir);
  } catch (const mgtcal::DatasetError&) {}
  return 0;
}
