#include "estimators/result.hpp"

namespace mgtcal {

std::string to_string(Status status) {
  switch (status) {
    case Status::Converged:
      return "Converged";
    case Status::NotConverged:
      return "NotConverged";
    case Status::IllConditioned:
      return "IllConditioned";
    case Status::Unobservable:
      return "Unobservable";
    case Status::NotPositiveDefinite:
      return "NotPositiveDefinite";
    case Status::TooFewSamples:
      return "TooFewSamples";
    case Status::BadInput:
      return "BadInput";
  }
  return "unknown";
}

}  // namespace mgtcal
