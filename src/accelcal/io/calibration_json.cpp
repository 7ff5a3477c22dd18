// SPDX-License-Identifier: MIT
#include "accelcal/io/calibration_json.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <fmt/format.h>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/failure.hpp"
#include "accelcal/io/input.hpp"
#include "accelcal/io/output.hpp"

namespace accelcal::io {
namespace {

using Json = nlohmann::ordered_json;

// Condition numbers above this mean `correction` cannot be the inverse of a
// real sensor's response (those are close to 1): treat it as singular.
constexpr double kMaxCondition = 1e10;

// Arrays and objects nested deeper than this are refused while parsing:
// nlohmann copies, compares and prints values recursively, so 100 000
// nested brackets in an unknown key (200 kB) would overflow the stack when
// the key is copied into `extra`. A calibration and any note in it nest a
// few levels.
constexpr int kMaxJsonDepth = 64;
struct TooDeep {};

constexpr const char* kKnownCommon[] = {"format",       "version", "axes",         "method",
                                        "residual_rms", "poses",   "samples_used", "sensor_id",
                                        "unit",         "gravity"};
constexpr const char* kKeys1[] = {"a", "b", "a_sigma", "b_sigma"};
constexpr const char* kKeys2[] = {
    "a_x",       "b_x",       "alpha_deg",       "a_z",       "b_z",       "beta_deg",
    "a_x_sigma", "b_x_sigma", "alpha_deg_sigma", "a_z_sigma", "b_z_sigma", "beta_deg_sigma"};
constexpr const char* kKeys3[] = {"bias", "bias_sigma", "scale", "scale_sigma", "correction"};

// Thrown inside the parser and turned into an Error with the file name.
struct Refusal {
  std::string problem;
};

std::string num(double v) {
  return format_double(v);
}

std::string type_of(const Json& v) {
  return v.type_name();
}

const Json& require(const Json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw Refusal{std::string("missing key '") + key + "'"};
  return *it;
}

double number_value(const Json& v, const std::string& what) {
  if (!v.is_number()) throw Refusal{what + " must be a number, not " + type_of(v)};
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Refusal{what + " is not a finite number"};
  return d;
}

double get_number(const Json& j, const char* key) {
  return number_value(require(j, key), std::string("'") + key + "'");
}

long long get_integer(const Json& j, const char* key) {
  const Json& v = require(j, key);
  const std::string what = std::string("'") + key + "'";
  if (v.is_number_integer()) return v.get<long long>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15)
      return static_cast<long long>(d);
  }
  throw Refusal{what + " must be an integer, not " + (v.is_number() ? v.dump() : type_of(v))};
}

std::string get_string(const Json& j, const char* key) {
  const Json& v = require(j, key);
  if (!v.is_string())
    throw Refusal{std::string("'") + key + "' must be a string, not " + type_of(v)};
  return v.get<std::string>();
}

Eigen::Vector3d get_vector3(const Json& j, const char* key) {
  const Json& v = require(j, key);
  const std::string what = std::string("'") + key + "'";
  if (!v.is_array() || v.size() != 3) {
    throw Refusal{what + " must be an array of 3 numbers" +
                  (v.is_array() ? fmt::format(", it has {}", v.size()) : ", not " + type_of(v))};
  }
  Eigen::Vector3d r;
  for (Eigen::Index i = 0; i < 3; ++i) {
    r[i] = number_value(v[static_cast<std::size_t>(i)], fmt::format("{}[{}]", what, i));
  }
  return r;
}

Eigen::Matrix3d get_matrix3(const Json& j, const char* key) {
  const Json& v = require(j, key);
  const std::string what = std::string("'") + key + "'";
  const std::string shape = what + " must be 3 rows of 3 numbers ([[..],[..],[..]], row-major)";
  if (!v.is_array() || v.size() != 3) throw Refusal{shape};
  Eigen::Matrix3d m;
  for (std::size_t r = 0; r < 3; ++r) {
    if (!v[r].is_array() || v[r].size() != 3) throw Refusal{shape};
    for (std::size_t c = 0; c < 3; ++c) {
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          number_value(v[r][c], fmt::format("{}[{}][{}]", what, r, c));
    }
  }
  return m;
}

bool is_known(const std::string& key, int axes) {
  for (const char* k : kKnownCommon) {
    if (key == k) return true;
  }
  if (axes == 1) {
    for (const char* k : kKeys1) {
      if (key == k) return true;
    }
  } else if (axes == 2) {
    for (const char* k : kKeys2) {
      if (key == k) return true;
    }
  } else {
    for (const char* k : kKeys3) {
      if (key == k) return true;
    }
  }
  return false;
}

// Problems shared by every parameter: finite, and a sigma must not be negative.
std::string check_value(const char* key, double v) {
  if (!std::isfinite(v)) return std::string("'") + key + "' is not a finite number";
  return {};
}

std::string check_sigma(const char* key, double v) {
  if (!std::isfinite(v)) return std::string("'") + key + "' is not a finite number";
  if (v < 0.0) {
    return std::string("'") + key + "' is negative (" + num(v) +
           "): a standard uncertainty is >= 0";
  }
  return {};
}

std::string check_scale(const char* key, double v) {
  if (std::string p = check_value(key, v); !p.empty()) return p;
  if (!(std::abs(v) >= std::numeric_limits<double>::min())) {
    return std::string("'") + key +
           "' is zero: a sensor with zero sensitivity cannot be calibrated";
  }
  return {};
}

std::string check_vector(const char* key, const Eigen::Vector3d& v, bool sigma, bool positive) {
  for (Eigen::Index i = 0; i < 3; ++i) {
    const std::string k = fmt::format("{}[{}]", key, i);
    std::string p = sigma ? check_sigma(k.c_str(), v[i]) : check_value(k.c_str(), v[i]);
    if (p.empty() && positive && !(v[i] > 0.0)) {
      p = "'" + k + "' is " + num(v[i]) + ": a scale (the norm of a row of M) must be > 0";
    }
    if (!p.empty()) return p;
  }
  return {};
}

}  // namespace

std::string calibration_problem(const CalibrationFile& cal) {
  if (cal.axes < 1 || cal.axes > 3) {
    return fmt::format("'axes' is {}: it must be 1, 2 or 3", cal.axes);
  }
  if (cal.method.empty()) return "'method' is empty: it says how the calibration was obtained";
  if (std::string p = check_sigma("residual_rms", cal.residual_rms); !p.empty()) {
    return !std::isfinite(cal.residual_rms) ? p : "'residual_rms' is negative";
  }
  if (cal.poses < 0) return fmt::format("'poses' is negative ({})", cal.poses);
  if (cal.samples_used < 0) {
    return fmt::format("'samples_used' is negative ({})", cal.samples_used);
  }
  if (cal.gravity && (!std::isfinite(*cal.gravity) || !(*cal.gravity > 0.0))) {
    return "'gravity' is " + num(*cal.gravity) + ": it must be a finite number > 0";
  }
  std::string p;
  auto first = [&p](std::string q) {
    if (p.empty()) p = std::move(q);
  };
  if (cal.axes == 1) {
    const Calibration1& c = cal.one;
    first(check_scale("a", c.a));
    first(check_value("b", c.b));
    first(check_sigma("a_sigma", c.a_sigma));
    first(check_sigma("b_sigma", c.b_sigma));
  } else if (cal.axes == 2) {
    const Calibration2& c = cal.two;
    first(check_scale("a_x", c.a_x));
    first(check_value("b_x", c.b_x));
    first(check_value("alpha_deg", c.alpha_deg));
    first(check_scale("a_z", c.a_z));
    first(check_value("b_z", c.b_z));
    first(check_value("beta_deg", c.beta_deg));
    first(check_sigma("a_x_sigma", c.a_x_sigma));
    first(check_sigma("b_x_sigma", c.b_x_sigma));
    first(check_sigma("alpha_deg_sigma", c.alpha_deg_sigma));
    first(check_sigma("a_z_sigma", c.a_z_sigma));
    first(check_sigma("b_z_sigma", c.b_z_sigma));
    first(check_sigma("beta_deg_sigma", c.beta_deg_sigma));
  } else {
    const Calibration3& c = cal.three;
    first(check_vector("bias", c.bias, false, false));
    first(check_vector("bias_sigma", c.bias_sigma, true, false));
    first(check_vector("scale", c.scale, false, true));
    first(check_vector("scale_sigma", c.scale_sigma, true, false));
    if (p.empty()) {
      if (!c.correction.allFinite()) return "'correction' has a non-finite entry";
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(c.correction);
      const Eigen::Vector3d s = svd.singularValues();  // descending
      // A singular value below 3·ε·s[0] is rounding, not information: an
      // exactly rank-deficient matrix gives 0 on one machine and 1e-17 on
      // another (fused multiply-add on ARM).
      const bool rank_deficient = !(s[2] > 3.0 * std::numeric_limits<double>::epsilon() * s[0]);
      if (rank_deficient || s[0] / s[2] > kMaxCondition) {
        return "'correction' is singular (determinant " + num(c.correction.determinant()) +
               ", condition number " +
               (rank_deficient ? std::string("infinite") : num(s[0] / s[2])) +
               "): it cannot be the inverse of a sensor's response";
      }
    }
  }
  return p;
}

namespace {

// The "temperature" object's drift terms, or a problem in words ("" = fine).
std::string parse_drift(const Json& t, int axes, BiasDrift* out) {
  if (!t.is_object()) return "'temperature' must be an object, not " + type_of(t);
  if (!t.contains("bias_per_c")) return "";  // other temperature notes: nothing to apply
  const Json& k = t["bias_per_c"];
  if (!t.contains("reference_c") || !t["reference_c"].is_number() ||
      !std::isfinite(t["reference_c"].get<double>())) {
    return "'temperature.reference_c' must be a finite number (the temperature of 'bias')";
  }
  if (!k.is_array() || k.size() != static_cast<std::size_t>(axes)) {
    return fmt::format("'temperature.bias_per_c' must be an array of {} numbers (one per axis)",
                       axes);
  }
  out->reference_c = t["reference_c"].get<double>();
  const int slots[3][3] = {{0, -1, -1}, {0, 2, -1}, {0, 1, 2}};
  for (std::size_t i = 0; i < k.size(); ++i) {
    if (!k[i].is_number() || !std::isfinite(k[i].get<double>())) {
      return "'temperature.bias_per_c' holds " + k[i].dump() + ": not a finite number";
    }
    out->per_c[slots[axes - 1][i]] = k[i].get<double>();
  }
  return "";
}

}  // namespace

std::optional<BiasDrift> bias_drift(const CalibrationFile& cal) {
  const auto it = cal.extra.find("temperature");
  if (it == cal.extra.end()) return std::nullopt;
  if (!it->is_object() || !it->contains("bias_per_c")) return std::nullopt;
  BiasDrift d;
  if (!parse_drift(*it, cal.axes, &d).empty()) return std::nullopt;
  return d;
}

namespace {

// "invalid JSON at column C: what" with the line and column (1-based) of
// the byte offset nlohmann reports.
[[noreturn]] void throw_parse_error(const nlohmann::json::parse_error& e, const std::string& text,
                                    const std::string& name) {
  long long line = 1;
  long long column = 1;
  const std::size_t stop = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
  for (std::size_t i = 0; i < stop; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  std::string detail = e.what();
  const std::size_t at = detail.find("column ");
  const std::size_t colon = at == std::string::npos ? at : detail.find(": ", at);
  if (colon != std::string::npos) detail = detail.substr(colon + 2);
  throw impl::Failure(
      impl::input_error(name, line, fmt::format("invalid JSON at column {}: {}", column, detail)));
}

Json parse_json(const std::string& text, const std::string& name) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw impl::Failure(
        impl::input_error(name, 1, "empty file: expected a calibration JSON object"));
  }
  try {
    return Json::parse(text, [](int depth, Json::parse_event_t, Json&) {
      if (depth > kMaxJsonDepth) throw TooDeep{};
      return true;
    });
  } catch (const TooDeep&) {
    throw impl::Failure(impl::input_error(
        name, fmt::format("JSON nested more than {} levels deep: not a calibration file",
                          kMaxJsonDepth)));
  } catch (const nlohmann::json::out_of_range& e) {
    // nlohmann's only out_of_range while parsing: a number beyond double.
    std::string detail = e.what();
    const std::size_t close = detail.find("] ");
    if (close != std::string::npos) detail = detail.substr(close + 2);
    throw impl::Failure(
        impl::input_error(name, "invalid JSON: " + detail + " (not a finite number)"));
  } catch (const nlohmann::json::parse_error& e) {
    throw_parse_error(e, text, name);
  }
}

// format, version, axes, method, residual, counts and the optional keys.
void parse_header(const Json& j, CalibrationFile& cal) {
  if (!j.is_object()) throw Refusal{"the top level must be a JSON object, not " + type_of(j)};
  const Json& format = require(j, "format");
  if (!format.is_string() || format.get<std::string>() != kCalibrationFormat) {
    throw Refusal{"'format' is " + format.dump() + ", not \"" + kCalibrationFormat +
                  "\": this is not an accelcal calibration file"};
  }
  const long long version = get_integer(j, "version");
  if (version > kCalibrationVersion) {
    throw Refusal{
        fmt::format("'version' is {}, newer than this accelcal reads ({}): use a newer "
                    "accelcal",
                    version, kCalibrationVersion)};
  }
  if (version < 1) throw Refusal{fmt::format("'version' is {}: it must be >= 1", version)};
  const long long axes = get_integer(j, "axes");
  if (axes < 1 || axes > 3) {
    throw Refusal{fmt::format("'axes' is {}: it must be 1, 2 or 3", axes)};
  }
  cal.axes = static_cast<int>(axes);
  cal.method = get_string(j, "method");
  cal.residual_rms = get_number(j, "residual_rms");
  const long long poses = get_integer(j, "poses");
  if (poses < 0 || poses > std::numeric_limits<int>::max()) {
    throw Refusal{fmt::format("'poses' is {}: it must be a count >= 0", poses)};
  }
  cal.poses = static_cast<int>(poses);
  cal.samples_used = get_integer(j, "samples_used");
  if (j.contains("sensor_id")) cal.sensor_id = get_string(j, "sensor_id");
  if (j.contains("unit")) cal.unit = get_string(j, "unit");
  if (j.contains("gravity")) cal.gravity = get_number(j, "gravity");
}

// The model's parameters and their σ, for cal.axes.
void parse_parameters(const Json& j, CalibrationFile& cal) {
  if (cal.axes == 1) {
    Calibration1& c = cal.one;
    c.a = get_number(j, "a");
    c.b = get_number(j, "b");
    c.a_sigma = get_number(j, "a_sigma");
    c.b_sigma = get_number(j, "b_sigma");
  } else if (cal.axes == 2) {
    Calibration2& c = cal.two;
    c.a_x = get_number(j, "a_x");
    c.b_x = get_number(j, "b_x");
    c.alpha_deg = get_number(j, "alpha_deg");
    c.a_z = get_number(j, "a_z");
    c.b_z = get_number(j, "b_z");
    c.beta_deg = get_number(j, "beta_deg");
    c.a_x_sigma = get_number(j, "a_x_sigma");
    c.b_x_sigma = get_number(j, "b_x_sigma");
    c.alpha_deg_sigma = get_number(j, "alpha_deg_sigma");
    c.a_z_sigma = get_number(j, "a_z_sigma");
    c.b_z_sigma = get_number(j, "b_z_sigma");
    c.beta_deg_sigma = get_number(j, "beta_deg_sigma");
  } else {
    Calibration3& c = cal.three;
    c.bias = get_vector3(j, "bias");
    c.bias_sigma = get_vector3(j, "bias_sigma");
    c.scale = get_vector3(j, "scale");
    c.scale_sigma = get_vector3(j, "scale_sigma");
    c.correction = get_matrix3(j, "correction");
  }
}

// parse_calibration, throwing a Failure.
CalibrationFile parse_checked(const std::string& text, const std::string& name) {
  const Json j = parse_json(text, name);
  CalibrationFile cal;
  try {
    parse_header(j, cal);
    parse_parameters(j, cal);
    if (std::string p = calibration_problem(cal); !p.empty()) throw Refusal{p};
    if (j.contains("temperature")) {
      BiasDrift d;
      if (std::string q = parse_drift(j["temperature"], cal.axes, &d); !q.empty()) throw Refusal{q};
    }
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!is_known(it.key(), cal.axes)) cal.extra[it.key()] = it.value();
    }
  } catch (const Refusal& r) {
    throw impl::Failure(impl::input_error(name, r.problem));
  }
  return cal;
}

}  // namespace

Expected<CalibrationFile> parse_calibration(const std::string& text, const std::string& name) {
  return impl::guarded([&] { return parse_checked(text, name); });
}

Expected<CalibrationFile> read_calibration(const std::string& path) {
  ACCELCAL_TRY_ASSIGN(const std::string text, read_whole_file(path));
  return parse_calibration(text, input_display_name(path));
}

Json calibration_to_json(const CalibrationFile& cal) {
  if (std::string p = calibration_problem(cal); !p.empty()) {
    throw std::invalid_argument("calibration_to_json: " + p);
  }
  Json j;
  j["format"] = kCalibrationFormat;
  j["version"] = kCalibrationVersion;
  j["axes"] = cal.axes;
  j["method"] = cal.method;
  if (cal.sensor_id) j["sensor_id"] = *cal.sensor_id;
  if (cal.unit) j["unit"] = *cal.unit;
  if (cal.gravity) j["gravity"] = *cal.gravity;
  j["residual_rms"] = cal.residual_rms;
  j["poses"] = cal.poses;
  j["samples_used"] = cal.samples_used;
  if (cal.axes == 1) {
    const Calibration1& c = cal.one;
    j["a"] = c.a;
    j["b"] = c.b;
    j["a_sigma"] = c.a_sigma;
    j["b_sigma"] = c.b_sigma;
  } else if (cal.axes == 2) {
    const Calibration2& c = cal.two;
    j["a_x"] = c.a_x;
    j["b_x"] = c.b_x;
    j["alpha_deg"] = c.alpha_deg;
    j["a_z"] = c.a_z;
    j["b_z"] = c.b_z;
    j["beta_deg"] = c.beta_deg;
    j["a_x_sigma"] = c.a_x_sigma;
    j["b_x_sigma"] = c.b_x_sigma;
    j["alpha_deg_sigma"] = c.alpha_deg_sigma;
    j["a_z_sigma"] = c.a_z_sigma;
    j["b_z_sigma"] = c.b_z_sigma;
    j["beta_deg_sigma"] = c.beta_deg_sigma;
  } else {
    const Calibration3& c = cal.three;
    auto vec = [](const Eigen::Vector3d& v) { return Json::array({v[0], v[1], v[2]}); };
    j["bias"] = vec(c.bias);
    j["bias_sigma"] = vec(c.bias_sigma);
    j["scale"] = vec(c.scale);
    j["scale_sigma"] = vec(c.scale_sigma);
    Json m = Json::array();
    for (Eigen::Index r = 0; r < 3; ++r) {
      m.push_back(Json::array({c.correction(r, 0), c.correction(r, 1), c.correction(r, 2)}));
    }
    j["correction"] = std::move(m);
  }
  if (cal.extra.is_object()) {
    for (auto it = cal.extra.begin(); it != cal.extra.end(); ++it) {
      if (!j.contains(it.key())) j[it.key()] = it.value();
    }
  }
  return j;
}

std::string calibration_to_text(const CalibrationFile& cal) {
  return calibration_to_json(cal).dump(2) + "\n";
}

Expected<void> write_calibration(const std::string& path, const CalibrationFile& cal) {
  const std::string text = calibration_to_text(cal);
  return write_file_atomically(path, text);
}

}  // namespace accelcal::io
