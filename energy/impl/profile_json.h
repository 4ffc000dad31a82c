#pragma once
// Reading energy profile files (small JSON objects) with errors that name the file, the field and the reason.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bap::energy_impl {

class ProfileJson {
 public:
  // Throws IoError (unreadable) or InputError (not JSON, not an object, or not `expected_kind`).
  ProfileJson(const std::filesystem::path& file, const std::string& expected_kind);

  std::string text(const std::string& key) const;                     // required string
  std::string text_or(const std::string& key, std::string fallback) const;
  double number(const std::string& key, bool allow_zero) const;      // required finite, > 0 (or >= 0)
  double number_or(const std::string& key, double fallback, bool allow_zero) const;
  std::vector<double> numbers(const std::string& key) const;         // required non-empty array of finite > 0
  std::vector<std::string> strings_or_empty(const std::string& key) const;  // optional array of strings
  bool has(const std::string& key) const { return j_.contains(key); }
  const std::string& file() const { return file_; }

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& why) const;
  std::string file_;
  nlohmann::json j_;
};

}  // namespace bap::energy_impl
