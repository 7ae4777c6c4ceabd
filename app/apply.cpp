#include "app/apply.hpp"

#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/dataset_io.hpp"

namespace mgtcal::app {
namespace {

void check_frame(const std::string& frame) {
  if (frame != "array" && frame != "ins" && frame != "nav")
    throw std::invalid_argument("the frame must be array, ins or nav, got '" + frame + "'");
}

/// Sensor v's corrected reading in the chosen frame.
Vec3 corrected(const Calibration& c, std::size_t v, const Sample& s, const std::string& frame) {
  if (frame == "array") return c.to_array(v, s.raw_nT[v]);
  if (frame == "ins") return c.to_ins(v, s.raw_nT[v]);
  return c.to_nav(v, s.raw_nT[v], s.ins_deg);
}

}  // namespace

Calibration read_calibration_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot open " + path);
  try {
    return calibration_from_json(nlohmann::json::parse(in));
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

Dataset apply_calibration(const Calibration& c, Dataset d, const std::string& frame) {
  check_frame(frame);
  if (c.sensor_count() != d.geometry.sensor_count())
    throw std::invalid_argument("the calibration has " + std::to_string(c.sensor_count()) + " sensors, the dataset " +
                                std::to_string(d.geometry.sensor_count()));
  for (Experiment& e : d.experiments) {
    for (Sample& s : e.samples) {
      std::vector<Vec3> out(s.raw_nT.size());
      for (std::size_t v = 0; v < out.size(); ++v) out[v] = corrected(c, v, s, frame);
      s.raw_nT = out;
    }
  }
  d.truth.reset();
  return d;
}

void check_plain_target(const Calibration& c, const std::string& frame, std::size_t sensor) {
  check_frame(frame);
  if (frame == "nav") throw std::invalid_argument("a plain x,y,z file has no attitudes, so no nav frame");
  if (sensor < 1 || sensor > c.sensor_count())
    throw std::invalid_argument("--sensor must be between 1 and " + std::to_string(c.sensor_count()));
}

std::vector<Vec3> apply_calibration(const Calibration& c, std::vector<Vec3> raw_nT, const std::string& frame,
                                    std::size_t sensor) {
  check_plain_target(c, frame, sensor);
  for (Vec3& b : raw_nT) b = frame == "array" ? c.to_array(sensor - 1, b) : c.to_ins(sensor - 1, b);
  return raw_nT;
}

}  // namespace mgtcal::app
