// Codec option values: the whole text, finite, in range; every other text is a usage error naming codec and key.
#include <catch2/catch.hpp>

#include "base/error.h"
#include "codecs/common/option_value.h"

using namespace bap;

TEST_CASE("codec option values: integers, numbers and flags", "[options]") {
  CHECK(parse_int_option("mpeg4", "step", "16") == 16);
  CHECK(parse_int_option("mpeg4", "step", "-3") == -3);
  CHECK(parse_double_option("zfp", "tolerance", "2.5e-3") == Approx(2.5e-3));
  CHECK(parse_flag_option("bapindex", "pack", ""));
  CHECK(parse_flag_option("bapindex", "pack", "true"));
  CHECK_FALSE(parse_flag_option("bapindex", "pack", "0"));
  for (const char* bad : {"", "16x", "x16", " 16", "1.5", "99999999999"})
    CHECK_THROWS_MATCHES(parse_int_option("mpeg4", "step", bad), UsageError,
                         Catch::Matchers::Predicate<UsageError>([&](const UsageError& e) {
                           return std::string(e.what()).find("mpeg4: option step: '" + std::string(bad) + "'") == 0;
                         }));
  for (const char* bad : {"", "nan", "inf", "1e999", "0.5cm"})
    CHECK_THROWS_AS(parse_double_option("zfp", "tolerance", bad), UsageError);
  CHECK_THROWS_WITH(parse_int_option("quant-xz", "level", "10", 0, 9), "quant-xz: option level: 10 is outside 0..9");
  CHECK_THROWS_WITH(parse_double_option("bounded-rans", "max-error", "-1", 0), Catch::Contains("is outside"));
  CHECK_THROWS_WITH(parse_flag_option("bapindex", "pack", "yes"), Catch::Contains("bapindex: option pack: 'yes'"));
}
