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

}  // namespace mgtcal::cli
