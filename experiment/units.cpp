#include "experiment/units.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace mgtcal::experiment {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'M', 'G', 'T', 'U', 'N', 'I', 'T', '1'};
constexpr std::uint32_t kByteOrder = 0x01020304u;
constexpr const char* kUnitsFolder = "units";
constexpr const char* kUnitSuffix = ".unit";
/// Caps what a damaged header can make the decoder allocate.
constexpr std::uint64_t kMaxLayout = 1u << 24;
/// Where the wall time and threads are: after the magic, the byte-order mark and four u64.
constexpr std::size_t kTimingOffset = 8 + 4 + 4 * 8;
constexpr std::size_t kHeaderBytes = kTimingOffset + 8 + 4;

/// The fixed part of a header.
Unit parse_header(const char* bytes, std::size_t size, const std::string& where) {
  if (size < kHeaderBytes || std::memcmp(bytes, kMagic, sizeof kMagic) != 0) {
    throw UnitError(where + ": not an mgtcal unit (or one of another version)");
  }
  std::uint32_t order;
  std::memcpy(&order, bytes + 8, 4);
  if (order != kByteOrder) throw UnitError(where + ": a unit written on a machine of another byte order");
  std::uint64_t v[4];
  std::memcpy(v, bytes + 12, sizeof v);
  Unit unit{v[0], v[1], v[2], v[3]};
  std::memcpy(&unit.wall_time_s, bytes + kTimingOffset, 8);
  std::memcpy(&unit.threads, bytes + kTimingOffset + 8, 4);
  if (unit.count == 0 || unit.first + unit.count > unit.point_trials) throw UnitError(where + ": bad trial range");
  return unit;
}

template <class T>
void put(std::string* out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  out->append(raw, sizeof(T));
}

void put_string(std::string* out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out->append(s);
}

std::string name_of(std::size_t point, std::size_t first) {
  std::ostringstream name;
  name << "point_" << std::setw(6) << std::setfill('0') << point << ".trials_" << std::setw(10) << first
       << kUnitSuffix;
  return name.str();
}

}  // namespace

std::vector<Unit> plan_units(const std::vector<std::size_t>& points, const std::vector<std::size_t>& trials,
                             std::size_t unit_trials) {
  if (unit_trials == 0) throw std::logic_error("plan_units: unit_trials is 0");
  std::vector<Unit> units;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t first = 0; first < trials[i]; first += unit_trials) {
      units.push_back(Unit{points[i], first, std::min(unit_trials, trials[i] - first), trials[i]});
    }
  }
  return units;
}

std::vector<Unit> shard_units(const std::vector<Unit>& units, std::size_t shard, std::size_t shards) {
  std::vector<Unit> mine;
  for (std::size_t i = shard; i < units.size(); i += shards) mine.push_back(units[i]);
  return mine;
}

// ---------------------------------------------------------------------------------------------

UnitEncoder::UnitEncoder(const Unit& unit) : unit_(unit) {
  bytes_.append(kMagic, sizeof kMagic);
  put<std::uint32_t>(&bytes_, kByteOrder);
  for (std::size_t v : {unit.point, unit.first, unit.count, unit.point_trials}) put<std::uint64_t>(&bytes_, v);
  put<double>(&bytes_, 0.0);
  put<std::int32_t>(&bytes_, 0);
}

void UnitEncoder::set_timing(double wall_time_s, int threads) {
  std::memcpy(bytes_.data() + kTimingOffset, &wall_time_s, sizeof wall_time_s);
  std::memcpy(bytes_.data() + kTimingOffset + 8, &threads, sizeof threads);
}

void UnitEncoder::add(std::size_t trial, const TrialResult& r) {
  if (trial != unit_.first + added_ || added_ == unit_.count) throw std::logic_error("UnitEncoder: trial out of order");
  if (added_ == 0) {
    solves_ = r.solves.size();
    metrics_ = r.keys->size();
    put<std::uint64_t>(&bytes_, solves_);
    put<std::uint64_t>(&bytes_, metrics_);
    for (const SolveRecord& s : r.solves) {
      put_string(&bytes_, s.key.stage);
      put_string(&bytes_, s.key.estimator);
      put<std::int32_t>(&bytes_, s.key.sensor);
    }
    for (const MetricKey& k : *r.keys) {
      put<std::uint64_t>(&bytes_, k.solve);
      put<std::int32_t>(&bytes_, k.sensor);
      put_string(&bytes_, k.metric);
      put_string(&bytes_, k.data);
    }
  } else if (r.solves.size() != solves_ || r.keys->size() != metrics_) {
    throw std::logic_error("UnitEncoder: a trial's layout differs from the first trial's");
  }
  if (r.values.size() != metrics_ || r.bound_variance.size() != metrics_) {
    throw std::logic_error("UnitEncoder: values and keys differ in number");
  }
  put<std::uint64_t>(&bytes_, trial);
  for (const SolveRecord& s : r.solves) put<std::uint8_t>(&bytes_, static_cast<std::uint8_t>(s.status));
  for (const SolveRecord& s : r.solves) put<double>(&bytes_, s.wall_time_s);
  const std::size_t at = bytes_.size();
  bytes_.resize(at + 2 * metrics_ * sizeof(double));
  std::memcpy(bytes_.data() + at, r.values.data(), metrics_ * sizeof(double));
  std::memcpy(bytes_.data() + at + metrics_ * sizeof(double), r.bound_variance.data(), metrics_ * sizeof(double));
  ++added_;
}

const std::string& UnitEncoder::bytes() const {
  if (added_ != unit_.count) throw std::logic_error("UnitEncoder: the unit is not complete");
  return bytes_;
}

// ---------------------------------------------------------------------------------------------

template <class T>
T UnitDecoder::read() {
  if (bytes_.size() - pos_ < sizeof(T)) throw UnitError(where_ + ": truncated unit");
  T value;
  std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
  pos_ += sizeof(T);
  return value;
}

std::string UnitDecoder::read_string() {
  const auto n = read<std::uint32_t>();
  if (bytes_.size() - pos_ < n) throw UnitError(where_ + ": truncated unit");
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

UnitDecoder::UnitDecoder(const std::string& bytes, std::string where) : bytes_(bytes), where_(std::move(where)) {
  unit_ = parse_header(bytes_.data(), bytes_.size(), where_);
  pos_ = kHeaderBytes;
  const auto solves = read<std::uint64_t>();
  const auto metrics = read<std::uint64_t>();
  if (solves > kMaxLayout || metrics > kMaxLayout) throw UnitError(where_ + ": bad layout");
  solves_.resize(solves);
  for (SolveRecord& s : solves_) {
    s.key.stage = read_string();
    s.key.estimator = read_string();
    s.key.sensor = read<std::int32_t>();
  }
  std::vector<MetricKey> keys(metrics);
  for (MetricKey& k : keys) {
    k.solve = read<std::uint64_t>();
    k.sensor = read<std::int32_t>();
    k.metric = read_string();
    k.data = read_string();
    if (k.solve >= solves) throw UnitError(where_ + ": bad layout");
  }
  keys_ = std::make_shared<const std::vector<MetricKey>>(std::move(keys));
  const std::size_t per_trial = 8 + solves * 9 + metrics * 16;
  if ((bytes_.size() - pos_) != per_trial * unit_.count) throw UnitError(where_ + ": truncated or overlong unit");
}

bool UnitDecoder::next(std::size_t* trial, TrialResult* r) {
  if (decoded_ == unit_.count) return false;
  *trial = read<std::uint64_t>();
  if (*trial != unit_.first + decoded_) throw UnitError(where_ + ": trials out of order");
  // A result reused from the previous call already holds the layout (the same for every trial).
  if (r->solves.size() != solves_.size()) r->solves = solves_;
  for (SolveRecord& s : r->solves) {
    const auto status = read<std::uint8_t>();
    if (status > static_cast<std::uint8_t>(Status::BadInput)) throw UnitError(where_ + ": bad status");
    s.status = static_cast<Status>(status);
  }
  for (SolveRecord& s : r->solves) s.wall_time_s = read<double>();
  r->keys = keys_;
  const std::size_t m = keys_->size();
  r->values.resize(m);
  r->bound_variance.resize(m);
  std::memcpy(r->values.data(), bytes_.data() + pos_, m * sizeof(double));
  std::memcpy(r->bound_variance.data(), bytes_.data() + pos_ + m * sizeof(double), m * sizeof(double));
  pos_ += 2 * m * sizeof(double);
  ++decoded_;
  return true;
}

Unit read_unit_file_header(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  char header[kHeaderBytes];
  if (!in.read(header, sizeof header)) throw UnitError(file.string() + ": not an mgtcal unit (too short or unreadable)");
  return parse_header(header, sizeof header, file.string());
}

// ---------------------------------------------------------------------------------------------

fs::path units_folder(const fs::path& out) { return out / kUnitsFolder; }

fs::path unit_file(const fs::path& out, const Unit& unit) { return units_folder(out) / name_of(unit.point, unit.first); }

std::vector<fs::path> all_unit_files(const fs::path& out) {
  std::vector<fs::path> files;
  const fs::path folder = units_folder(out);
  if (!fs::is_directory(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 5 && name.compare(name.size() - 5, 5, kUnitSuffix) == 0) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::size_t unit_file_point(const fs::path& file) {
  const std::string name = file.filename().string();
  // point_NNNNNN.trials_FFFFFFFFFF.unit
  if (name.size() != 6 + 6 + 8 + 10 + 5 || name.compare(0, 6, "point_") != 0 || name.compare(12, 8, ".trials_") != 0) {
    throw UnitError(file.string() + ": not a unit file's name");
  }
  const std::string digits = name.substr(6, 6);
  if (digits.find_first_not_of("0123456789") != std::string::npos) throw UnitError(file.string() + ": not a unit file's name");
  return std::stoul(digits);
}

std::vector<fs::path> point_unit_files(const fs::path& out, std::size_t point) {
  std::vector<fs::path> files;
  const std::string prefix = name_of(point, 0).substr(0, 12);
  for (const fs::path& f : all_unit_files(out)) {
    if (f.filename().string().compare(0, prefix.size(), prefix) == 0) files.push_back(f);
  }
  return files;
}

}  // namespace mgtcal::experiment
