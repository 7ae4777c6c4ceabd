#include "sim/geomagnetic.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <thread>
#include <vector>

#include <GeographicLib/MagneticModel.hpp>
#include <GeographicLib/SphericalEngine.hpp>

#include "core/input_file.hpp"
#include "core/text.hpp"

namespace mgtcal::sim {

namespace fs = std::filesystem;

namespace {

// WMM2025 technical report: the model is valid for five years from its epoch, from 1 km below
// to 850 km above the WGS-84 ellipsoid; its reference radius is 6371200 m.
constexpr double kWmmLifetimeYears = 5.0;
constexpr double kWmmMinHeight_m = -1000.0;
constexpr double kWmmMaxHeight_m = 850000.0;
constexpr double kWmmRadius_m = 6371200.0;
constexpr std::size_t kGeographicLibIdLength = 8;
// The bounded reader's limits (core/input_file.hpp) for model files, so that a folder, a FIFO, a
// device or a runaway file named as a model is refused before anything reads it. NOAA's
// coefficient file: a degree-12 model is 6 kB, the high-resolution WMMHR (degree 133) 0.5 MB. A
// GeographicLib model: its metadata is a page of text; its coefficients, about N^2 doubles a set
// for degree N, are 5 MB a set for a degree-790 crustal model, 0.2 GB for 40 yearly sets.
constexpr std::size_t kMaxCoefficientFileBytes = std::size_t{16} << 20;
constexpr std::size_t kMaxModelMetadataBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxModelCoefficientBytes = std::size_t{1} << 30;

std::string format_number(double value, int decimals) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << value;
  return out.str();
}

// --- NOAA coefficient file -------------------------------------------------------------------

struct WmmCoefficients {
  double epoch = 0.0;
  std::string model_name;  // e.g. "WMM-2025"
  std::string release_date;
  int degree = 0;
  // Schmidt semi-normalised Gauss coefficients g, h (nT) and their rates (nT/yr), [n][m].
  std::vector<std::vector<double>> g, h, g_dot, h_dot;
};

[[noreturn]] void fail_cof(const fs::path& file, int line, const std::string& problem) {
  throw GeomagneticError(file.string() + ":" + std::to_string(line) + ": " + problem);
}

/// A model file through the bounded reader: only checked when `text` is null (GeographicLib reads it).
void read_model_file(const fs::path& file, std::size_t max_bytes, std::string* text) {
  try {
    if (text == nullptr) {
      check_input_file(file, max_bytes);
    } else {
      *text = read_input_file(file, max_bytes);
    }
  } catch (const InputFileError& e) {
    throw GeomagneticError("geomagnetic model file " + std::string(e.what()));
  }
}

WmmCoefficients read_wmm_cof(const fs::path& file) {
  std::string bytes;
  read_model_file(file, kMaxCoefficientFileBytes, &bytes);
  std::istringstream in(normalized_text(bytes));
  WmmCoefficients c;
  struct Term {
    int n, m;
    double g, h, g_dot, h_dot;
  };
  std::vector<Term> terms;
  std::string text;
  int line = 0;
  bool have_header = false;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream fields(text);
    if (!have_header) {
      if (!(fields >> c.epoch >> c.model_name)) fail_cof(file, line, "expected the header 'epoch model date'");
      fields >> c.release_date;
      have_header = true;
      continue;
    }
    std::string first;
    if (!(fields >> first)) continue;
    if (first.rfind("9999", 0) == 0) break;
    Term t{};
    std::istringstream rest(text);
    if (!(rest >> t.n >> t.m >> t.g >> t.h >> t.g_dot >> t.h_dot)) {
      fail_cof(file, line, "expected 'n m g h g_dot h_dot'");
    }
    if (t.n < 1 || t.m < 0 || t.m > t.n) fail_cof(file, line, "degree/order out of range");
    terms.push_back(t);
  }
  if (!have_header || terms.empty()) throw GeomagneticError(file.string() + ": no coefficients");
  for (const auto& t : terms) c.degree = std::max(c.degree, t.n);
  const auto zeros = std::vector<std::vector<double>>(c.degree + 1, std::vector<double>(c.degree + 1, 0.0));
  c.g = c.h = c.g_dot = c.h_dot = zeros;
  for (const auto& t : terms) {
    c.g[t.n][t.m] = t.g;
    c.h[t.n][t.m] = t.h;
    c.g_dot[t.n][t.m] = t.g_dot;
    c.h_dot[t.n][t.m] = t.h_dot;
  }
  return c;
}

// --- GeographicLib model files -----------------------------------------------------------------

void put_le(std::string& out, std::uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

void put_double(std::string& out, double value) {
  std::uint64_t bits;
  static_assert(sizeof bits == sizeof value, "IEEE double expected");
  std::memcpy(&bits, &value, sizeof bits);
  put_le(out, bits, 8);
}

// One coefficient set of a .wmm.cof file: N, M (int32), then the cosine coefficients C_nm in
// column-major (m-major) order, m = 0..M, n = m..N, then the sine coefficients S_nm likewise
// from m = 1. GeographicLib's potential is V = a sum (a/r)^(n+1) (C_nm cos m lon + S_nm sin m lon)
// P_nm(sin lat) with Schmidt semi-normalised P_nm, so C = g and S = h, the degree-0 term 0.
void put_coefficient_set(std::string& out, const std::vector<std::vector<double>>& C,
                         const std::vector<std::vector<double>>& S, int N) {
  put_le(out, static_cast<std::uint32_t>(N), 4);
  put_le(out, static_cast<std::uint32_t>(N), 4);
  for (int m = 0; m <= N; ++m)
    for (int n = m; n <= N; ++n) put_double(out, C[n][m]);
  for (int m = 1; m <= N; ++m)
    for (int n = m; n <= N; ++n) put_double(out, S[n][m]);
}

// 8 printable characters, the signature that ties the two files together.
std::string geographiclib_id(const std::string& model_name) {
  std::string id;
  for (char ch : model_name) {
    const auto byte = static_cast<unsigned char>(ch);
    if (std::isalnum(byte)) id.push_back(static_cast<char>(std::toupper(byte)));
  }
  id.resize(kGeographicLibIdLength, 'M');
  return id;
}

std::string metadata_text(const WmmCoefficients& c, const std::string& model_name, const std::string& id) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "WMMF-2\n"
      << "# Converted by mgtcal from NOAA's " << c.model_name << " coefficient file.\n"
      << "Name " << model_name << "\n"
      << "Description World Magnetic Model " << c.model_name << "\n"
      << "ReleaseDate " << c.release_date << "\n"
      << "Radius " << kWmmRadius_m << "\n"
      << "NumModels 1\n"
      << "Epoch " << c.epoch << "\n"
      << "MinTime " << c.epoch << "\n"
      << "MaxTime " << c.epoch + kWmmLifetimeYears << "\n"
      << "MinHeight " << kWmmMinHeight_m << "\n"
      << "MaxHeight " << kWmmMaxHeight_m << "\n"
      << "Normalization schmidt\n"
      << "ByteOrder little\n"
      << "ID " << id << "\n";
  return out.str();
}

// Writes `bytes` to a unique temporary name beside `target`, then renames it over `target`:
// rename is atomic within a file system, so a reader sees the whole file or none.
void write_atomically(const fs::path& target, const std::string& bytes) {
  static std::atomic<unsigned> counter{0};
  const std::size_t thread_tag = std::hash<std::thread::id>{}(std::this_thread::get_id());
  fs::path temp = target;
  temp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(thread_tag) + "-" + std::to_string(counter++);
  {
    std::ofstream out(temp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw GeomagneticError("cannot write " + temp.string());
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw GeomagneticError("cannot create " + target.string());
  }
}

std::uint64_t fnv1a_64(const std::string& bytes) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char ch : bytes) hash = (hash ^ ch) * 1099511628211ull;
  return hash;
}

// The two files of a GeographicLib model.
struct ModelFiles {
  std::string metadata;      // <stem>.wmm
  std::string coefficients;  // <stem>.wmm.cof
};

ModelFiles geographiclib_files(const WmmCoefficients& c, const std::string& model_name) {
  const std::string id = geographiclib_id(c.model_name);
  ModelFiles files{metadata_text(c, model_name, id), id};
  put_coefficient_set(files.coefficients, c.g, c.h, c.degree);          // the field at the epoch
  put_coefficient_set(files.coefficients, c.g_dot, c.h_dot, c.degree);  // its rate of change, per year
  return files;
}

void write_model(const ModelFiles& files, const fs::path& folder, const std::string& stem) {
  // The metadata file is renamed into place last: its presence means the model is complete.
  write_atomically(folder / (stem + ".wmm.cof"), files.coefficients);
  write_atomically(folder / (stem + ".wmm"), files.metadata);
}

// The source tree's sim/data, or the folder the environment's MGTCAL_DATA_DIR names: an installed
// Python module, which outlives the checkout it was built from, points it at its own copy.
fs::path data_folder() {
  const char* folder = std::getenv("MGTCAL_DATA_DIR");
  return folder != nullptr && *folder != '\0' ? fs::path(folder) : fs::path(MGTCAL_DATA_DIR);
}

// The cache names the converted built-in model by a hash of the converted files, so neither an
// updated WMM2025.COF nor a changed converter ever meets a stale conversion.
fs::path builtin_model_folder(std::string* stem) {
  const ModelFiles files =
      geographiclib_files(read_wmm_cof(data_folder() / "WMM2025.COF"), GeomagneticModel::kBuiltinName);
  std::ostringstream name;
  name << GeomagneticModel::kBuiltinName << "-" << std::hex << std::setw(16) << std::setfill('0')
       << fnv1a_64(files.metadata + files.coefficients);
  *stem = name.str();
  std::error_code ec;
  const fs::path folder = fs::temp_directory_path(ec) / "mgtcal-models";
  if (ec) throw GeomagneticError("no temporary directory for the converted geomagnetic model");
  if (!fs::exists(folder / (*stem + ".wmm"))) {
    fs::create_directories(folder, ec);
    if (!fs::is_directory(folder)) throw GeomagneticError("cannot create the model cache " + folder.string());
    write_model(files, folder, *stem);
  }
  return folder;
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return text;
}

std::string installed_models(const fs::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".wmm") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return list.empty() ? "none installed" : "installed: " + list;
}

/// GeographicLib's spherical-harmonic engine keeps one static table of square roots, which each
/// model's constructor enlarges to the model's degree when it is too small: a data race when two
/// threads load their first models at once (ThreadSanitizer found it). Made once, under C++'s
/// thread-safe initialisation of a static, as large as GeographicLib's documentation says every
/// extant magnetic and gravity model needs (degree 2190), the table is only read afterwards.
void make_root_table_once() {
  static const bool made = [] {
    GeographicLib::SphericalEngine::RootTable(2190);
    return true;
  }();
  (void)made;
}

std::shared_ptr<const GeographicLib::MagneticModel> load(const std::string& name) {
  make_root_table_once();
  std::string stem = name;
  fs::path folder;
  if (lower(name) == GeomagneticModel::kBuiltinName) {
    folder = builtin_model_folder(&stem);
  } else {
    folder = GeographicLib::MagneticModel::DefaultMagneticPath();
    if (!fs::exists(folder / (name + ".wmm"))) {
      throw GeomagneticError("unknown geomagnetic model '" + name + "': not built in (" +
                             GeomagneticModel::kBuiltinName + ") and not found in GeographicLib's magnetic path " +
                             folder.string() + " (" + installed_models(folder) + ")");
    }
  }
  read_model_file(folder / (stem + ".wmm"), kMaxModelMetadataBytes, nullptr);
  read_model_file(folder / (stem + ".wmm.cof"), kMaxModelCoefficientBytes, nullptr);
  try {
    return std::make_shared<const GeographicLib::MagneticModel>(stem, folder.string());
  } catch (const std::exception& e) {
    throw GeomagneticError("cannot load geomagnetic model '" + name + "': " + e.what());
  }
}

}  // namespace

std::string Site::validate() const {
  if (!std::isfinite(latitude_deg) || std::abs(latitude_deg) > 90.0) {
    return "site latitude_deg " + format_number(latitude_deg, 6) + " is not in [-90, 90]";
  }
  if (!std::isfinite(longitude_deg)) return "site longitude_deg is not finite";
  if (!std::isfinite(height_m)) return "site height_m is not finite";
  return {};
}

std::string Site::to_string() const {
  return format_number(std::abs(latitude_deg), 4) + (latitude_deg >= 0 ? " N, " : " S, ") +
         format_number(std::abs(longitude_deg), 4) + (longitude_deg >= 0 ? " E, " : " W, ") +
         format_number(height_m, 1) + " m";
}

double parse_decimal_year(const std::string& text) {
  const std::string usage = "bad date '" + text + "': expected a decimal year such as 2025.5 or YYYY-MM-DD";
  int year = 0, month = 0, day = 0;
  char dash1 = 0, dash2 = 0, extra = 0;
  std::istringstream date(text);
  if (text.size() == 10 && (date >> year >> dash1 >> month >> dash2 >> day) && dash1 == '-' && dash2 == '-' &&
      !(date >> extra)) {
    const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    const int month_days[12] = {31, leap ? 29 : 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (month < 1 || month > 12) {
      throw std::invalid_argument(usage + " (month " + std::to_string(month) + " does not exist)");
    }
    if (day < 1 || day > month_days[month - 1]) {
      throw std::invalid_argument(usage + " (day " + std::to_string(day) + " does not exist in that month)");
    }
    int day_of_year = day;
    for (int m = 0; m + 1 < month; ++m) day_of_year += month_days[m];
    return year + (day_of_year - 1) / (leap ? 366.0 : 365.0);
  }
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) throw std::invalid_argument(usage);
  return value;
}

GeomagneticModel::GeomagneticModel(const std::string& name) : name_(name), model_(load(name)) {}

GeomagneticElements GeomagneticModel::evaluate(const Site& site, double decimal_year) const {
  const std::string problem = site.validate();
  if (!problem.empty()) throw GeomagneticError(problem, GeomagneticError::Cause::Site);
  if (!(decimal_year >= min_year() && decimal_year <= max_year())) {
    throw GeomagneticError("date " + format_number(decimal_year, 3) + " is outside the validity of " + name_ + " (" +
                               format_number(min_year(), 1) + " to " + format_number(max_year(), 1) + ")",
                           GeomagneticError::Cause::Date);
  }
  if (!(site.height_m >= min_height_m() && site.height_m <= max_height_m())) {
    throw GeomagneticError("height " + format_number(site.height_m, 1) + " m is outside the validity of " + name_ +
                               " (" + format_number(min_height_m(), 0) + " to " + format_number(max_height_m(), 0) +
                               " m above the ellipsoid)",
                           GeomagneticError::Cause::Height);
  }
  GeomagneticElements e;
  double Bx, By, Bz, Bxt, Byt, Bzt;
  (*model_)(decimal_year, site.latitude_deg, site.longitude_deg, site.height_m, Bx, By, Bz, Bxt, Byt, Bzt);
  e.B_enu_nT = Vec3(Bx, By, Bz);
  e.dB_enu_nT_per_yr = Vec3(Bxt, Byt, Bzt);
  GeographicLib::MagneticModel::FieldComponents(Bx, By, Bz, Bxt, Byt, Bzt, e.H_nT, e.F_nT, e.D_deg, e.I_deg,
                                                e.dH_nT_per_yr, e.dF_nT_per_yr, e.dD_deg_per_yr, e.dI_deg_per_yr);
  return e;
}

std::string GeomagneticModel::description() const { return model_->Description(); }

// A model that leaves a limit out of its metadata (NaN) is not limited there.
double GeomagneticModel::min_year() const { return std::isnan(model_->MinTime()) ? -HUGE_VAL : model_->MinTime(); }
double GeomagneticModel::max_year() const { return std::isnan(model_->MaxTime()) ? HUGE_VAL : model_->MaxTime(); }
double GeomagneticModel::min_height_m() const {
  return std::isnan(model_->MinHeight()) ? -HUGE_VAL : model_->MinHeight();
}
double GeomagneticModel::max_height_m() const {
  return std::isnan(model_->MaxHeight()) ? HUGE_VAL : model_->MaxHeight();
}

void convert_wmm_cof(const fs::path& cof_file, const fs::path& folder, const std::string& stem,
                     const std::string& model_name) {
  write_model(geographiclib_files(read_wmm_cof(cof_file), model_name), folder, stem);
}

}  // namespace mgtcal::sim
