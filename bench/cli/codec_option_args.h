#pragma once
// The codec options as command-line flags, generated from the registry's declarations: one --NAME
// for each option name any codec declares (codecs that share a name share its meaning).
#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <vector>

#include "codecs/codec.h"

namespace bap::cli {

class CodecOptionArgs {
 public:
  // Adds the flags to `sub`: every option (encode), or only those a decoder reads (decode).
  void add(CLI::App& sub, bool decode_options_only);
  // The options given on the command line, for `entry`; UsageError naming any it does not declare.
  CodecOptions for_codec(const CodecEntry& entry) const;
  bool given(const std::string& name) const;
  std::string value(const std::string& name) const;
  // `--NAME 0|1|true|false` for a codec flag option becomes `--NAME=0` (CLI11 would take the value for
  // a stray argument), so every command takes the forms `codecs` shows: `--NAME 0`, `--NAME=0`, bare.
  static void join_flag_values(std::vector<std::string>& args);

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, CLI::Option*> flags_;
  bool decode_only_ = false;
};

}  // namespace bap::cli
