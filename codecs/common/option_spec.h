#pragma once
// Codec options, each declared once on its codec's entry (as Google Benchmark's BM_DEFINE_* flags):
// the declaration drives parsing, `bapbench codecs`, the encode/decode flags and the frontier sweeps.
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace bap {

// Options as the CLI gives them (`--fdf 6` → {"fdf","6"}); checked against the codec's OptionSpecs.
using CodecOptions = std::map<std::string, std::string>;

enum class OptionKind { integer, number, flag, choice, text };

struct OptionSpec {
  std::string name;
  OptionKind kind = OptionKind::text;
  std::string default_value;  // as a user writes it; for display too ("n-1" where the default depends on the clip)
  std::string help;
  double min = -std::numeric_limits<double>::infinity();  // integer, number
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices = {};  // choice
  std::string value_name = {};       // number/text: what the value is ("CM", "B[:I[,I...]]")
  bool decode = false;               // read by the decoder too: `bapbench decode --NAME` takes it

  // "INT 1..16", "auto|scalar|avx2", "0|1", "FLOAT", "CM" — for help and `bapbench codecs`.
  std::string type_label() const;
  // What a value may be, for error messages: "an integer in 1..16", "one of: selective, mean, weighted".
  std::string allowed() const;
  // Throws UsageError "<codec>: --<name>: '<text>' is not <allowed>" when the text is not a valid value.
  void check(const std::string& codec, const std::string& text) const;
};

// The small constructors codecs declare with.
OptionSpec int_option(std::string name, std::string default_value, double min, double max, std::string help);
OptionSpec number_option(std::string name, std::string value_name, std::string default_value, double min, double max,
                         std::string help);
OptionSpec flag_option(std::string name, bool default_on, std::string help);
OptionSpec choice_option(std::string name, std::vector<std::string> choices, std::string default_value,
                         std::string help);
OptionSpec text_option(std::string name, std::string value_name, std::string default_value, std::string help);

// One codec's given options, checked against its specs on construction (unknown name or bad value:
// UsageError naming the codec, the option and what is allowed). The getters return the given value or
// the declared default.
class OptionValues {
 public:
  OptionValues(std::string codec, const std::vector<OptionSpec>& specs, const CodecOptions& given);
  bool given(const std::string& name) const { return given_.count(name) != 0; }
  int integer(const std::string& name) const;
  double number(const std::string& name) const;
  bool flag(const std::string& name) const;
  const std::string& text(const std::string& name) const;  // choice and text options
  const std::string& codec() const { return codec_; }

 private:
  const OptionSpec& spec(const std::string& name) const;
  const std::string& raw(const std::string& name) const;
  std::string codec_;
  const std::vector<OptionSpec>* specs_;
  CodecOptions given_;
};

// A codec's frontier sweep, over its declared options: the grid is the product of the dimensions in
// the order listed (the first varies slowest). A value of "" leaves the option out (its default).
struct SweepDimension {
  std::string option;
  std::vector<std::string> full, reduced;  // reduced: the main job's coarser grid
};
std::vector<CodecOptions> sweep_grid(const std::vector<SweepDimension>& sweep, bool reduced);

// first, first·factor, … while ≤ last, written as option values ("{:g}": 0.5, 1, 4096).
std::vector<std::string> geometric_values(double first, double last, double factor);

}  // namespace bap
