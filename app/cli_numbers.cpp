#include <charconv>
#include <cmath>
#include <sstream>

#include "app/commands.hpp"

namespace mgtcal::cli {

CLI::Validator finite_in_range(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  return CLI::Validator(
      [lo, hi, text = range.str()](std::string& input) -> std::string {
        std::istringstream in(input);
        double value = 0.0;
        char extra = 0;
        if (!(in >> value) || in >> extra) return "'" + input + "' is not a number";
        // A NaN passes every comparison, so CLI::Range alone would let it through.
        if (!std::isfinite(value) || value < lo || value > hi) return input + " is not a finite number in " + text;
        return {};
      },
      "FLOAT in " + range.str());
}

CLI::Validator whole_number_in_range(std::uint64_t lo, std::uint64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& input) -> std::string {
        // Plain decimal digits only: CLI11 itself reads "-1" into an unsigned as 2^64 - 1, and
        // "010" as octal 8.
        const bool plain = !input.empty() && input.find_first_not_of("0123456789") == std::string::npos &&
                           (input.size() == 1 || input[0] != '0');
        std::uint64_t value = 0;
        const auto [end, error] = std::from_chars(input.data(), input.data() + input.size(), value);
        if (!plain || error != std::errc() || end != input.data() + input.size() || value < lo || value > hi)
          return "'" + input + "' is not a whole number in " + range;
        return {};
      },
      "INT in " + range);
}

}  // namespace mgtcal::cli
