// Codec option declarations: checking, defaults, messages, and the frontier sweep built from them.
#include <catch2/catch.hpp>

#include "base/error.h"
#include "codecs/common/option_spec.h"

using namespace bap;

namespace {

const std::vector<OptionSpec>& specs() {
  static const std::vector<OptionSpec> s = {
      int_option("step", "16", 1, 65535, "quantiser step"),
      number_option("max-error", "CM", "0.5", 1e-4, 1000, "bound"),
      flag_option("pack", false, "packed"),
      choice_option("lut", {"selective", "mean"}, "selective", "table mode"),
      text_option("bqp", "B[:I]", "", "free text"),
      int_option("nd", "n-1", 1, 100, "segment rows, default from the clip"),
  };
  return s;
}

std::string refusal(const CodecOptions& given) {
  try {
    OptionValues("codec-x", specs(), given);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("option values: the given value, else the declared default", "[options]") {
  const OptionValues none("codec-x", specs(), {});
  CHECK(none.integer("step") == 16);
  CHECK(none.number("max-error") == Approx(0.5));
  CHECK_FALSE(none.flag("pack"));
  CHECK(none.text("lut") == "selective");
  CHECK_FALSE(none.given("nd"));
  CHECK_THROWS_AS(none.integer("nd"), std::logic_error);  // "n-1" is a description, not a value

  const OptionValues some("codec-x", specs(), {{"step", "3"}, {"pack", "true"}, {"lut", "mean"}, {"nd", "7"}});
  CHECK(some.integer("step") == 3);
  CHECK(some.flag("pack"));
  CHECK(some.text("lut") == "mean");
  CHECK(some.given("nd"));
  CHECK(some.integer("nd") == 7);
  CHECK(OptionValues("codec-x", specs(), {{"pack", ""}}).flag("pack"));  // given bare
  CHECK_FALSE(OptionValues("codec-x", specs(), {{"pack", "0"}}).flag("pack"));
}

TEST_CASE("option values: every refusal names the codec, the option and what is allowed", "[options]") {
  CHECK(refusal({{"step", "0"}}) == "codec-x: --step: '0' is out of range; allowed: an integer in 1..65535");
  CHECK(refusal({{"step", "1.5"}}) == "codec-x: --step: '1.5' is not an integer; allowed: an integer in 1..65535");
  CHECK(refusal({{"step", " 16"}}).find("is not an integer") != std::string::npos);
  CHECK(refusal({{"max-error", "nan"}}) == "codec-x: --max-error: 'nan' is not a number; allowed: a number in 0.0001..1000");
  CHECK(refusal({{"max-error", "2000"}}).find("out of range") != std::string::npos);
  CHECK(refusal({{"pack", "yes"}}) == "codec-x: --pack: 'yes' is not a flag; allowed: 0 or 1 (true or false)");
  CHECK(refusal({{"lut", "median"}}) == "codec-x: --lut: 'median' is not a choice; allowed: one of: selective, mean");
  CHECK(refusal({{"stepp", "16"}}) ==
        "codec-x: unknown option --stepp (its options: --step, --max-error, --pack, --lut, --bqp, --nd)");
  CHECK(refusal({{"bqp", "anything"}}) == "(accepted)");  // text: the codec checks its own syntax
}

TEST_CASE("option specs label their type for help and listings", "[options]") {
  CHECK(specs()[0].type_label() == "INT");
  CHECK(specs()[1].type_label() == "CM");
  CHECK(specs()[2].type_label() == "0|1");
  CHECK(specs()[3].type_label() == "selective|mean");
  CHECK(specs()[4].type_label() == "B[:I]");
}

TEST_CASE("a frontier sweep is the product of its dimensions, the first varying slowest", "[options][frontier]") {
  const std::vector<SweepDimension> sweep = {{"closed-loop", {"", "1"}, {"1"}}, {"bits", {"4", "8"}, {"8"}}};
  const auto full = sweep_grid(sweep, false);
  REQUIRE(full.size() == 4);
  CHECK(full[0] == CodecOptions{{"bits", "4"}});  // "" leaves the option out
  CHECK(full[1] == CodecOptions{{"bits", "8"}});
  CHECK(full[2] == CodecOptions{{"bits", "4"}, {"closed-loop", "1"}});
  CHECK(full[3] == CodecOptions{{"bits", "8"}, {"closed-loop", "1"}});
  CHECK(sweep_grid(sweep, true) == std::vector<CodecOptions>{{{"bits", "8"}, {"closed-loop", "1"}}});
  CHECK(sweep_grid({}, false).empty());  // no sweep: not swept
  CHECK(geometric_values(1, 16, 2) == std::vector<std::string>{"1", "2", "4", "8", "16"});
  CHECK(geometric_values(0.5, 4, 4) == std::vector<std::string>{"0.5", "2"});
}
