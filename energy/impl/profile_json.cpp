#include "energy/impl/profile_json.h"

#include <cmath>

#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::energy_impl {

ProfileJson::ProfileJson(const std::filesystem::path& file, const std::string& expected_kind) : file_(file.string()) {
  std::string content = read_text_file(file, 1 << 20);
  try {
    j_ = nlohmann::json::parse(content);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError::at_byte(file_, e.byte, "not valid JSON");
  }
  if (!j_.is_object()) throw InputError::whole_file(file_, "a profile must be a JSON object");
  std::string kind = text("kind");
  if (kind != expected_kind)
    throw InputError::whole_file(file_, "field \"kind\" is \"" + kind + "\", expected \"" + expected_kind + "\"");
}

void ProfileJson::fail(const std::string& key, const std::string& why) const {
  throw InputError::whole_file(file_, "field \"" + key + "\": " + why);
}

std::string ProfileJson::text(const std::string& key) const {
  if (!j_.contains(key)) fail(key, "missing");
  if (!j_[key].is_string()) fail(key, "must be a string");
  return j_[key].get<std::string>();
}

std::string ProfileJson::text_or(const std::string& key, std::string fallback) const {
  return j_.contains(key) ? text(key) : fallback;
}

double ProfileJson::number(const std::string& key, bool allow_zero) const {
  if (!j_.contains(key)) fail(key, "missing");
  if (!j_[key].is_number()) fail(key, "must be a number");
  double v = j_[key].get<double>();
  if (!std::isfinite(v)) fail(key, "must be finite");
  if (v < 0 || (!allow_zero && v == 0)) fail(key, allow_zero ? "must not be negative" : "must be positive");
  return v;
}

double ProfileJson::number_or(const std::string& key, double fallback, bool allow_zero) const {
  return j_.contains(key) ? number(key, allow_zero) : fallback;
}

std::vector<double> ProfileJson::numbers(const std::string& key) const {
  if (!j_.contains(key)) fail(key, "missing");
  if (!j_[key].is_array() || j_[key].empty()) fail(key, "must be a non-empty array of numbers");
  std::vector<double> out;
  for (const auto& x : j_[key]) {
    if (!x.is_number()) fail(key, "must contain numbers only");
    double v = x.get<double>();
    if (!std::isfinite(v) || v <= 0) fail(key, "values must be finite and positive");
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> ProfileJson::strings_or_empty(const std::string& key) const {
  std::vector<std::string> out;
  if (!j_.contains(key)) return out;
  if (!j_[key].is_array()) fail(key, "must be an array of strings");
  for (const auto& x : j_[key]) {
    if (!x.is_string() || x.get<std::string>().empty()) fail(key, "must contain non-empty strings only");
    out.push_back(x.get<std::string>());
  }
  return out;
}

}  // namespace bap::energy_impl
