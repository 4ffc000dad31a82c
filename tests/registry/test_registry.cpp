// Every registry row, checked the same way: options declared once and consistent across codecs,
// frontier sweeps over declared options, capabilities that work.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <set>

#include "base/error.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "test_data.h"

using namespace bap;

TEST_CASE("registry: every declared default is accepted, every frontier point builds", "[registry][options]") {
  for (const CodecEntry& e : codec_registry()) {
    INFO(e.name);
    CHECK_NOTHROW(e.create({}));
    std::set<std::string> names;
    for (const OptionSpec& o : e.options) {
      INFO(o.name);
      CHECK(names.insert(o.name).second);  // declared once
      CHECK(!o.help.empty());
      // A default written as a value is one the codec takes (some describe a clip-dependent default).
      if (!o.default_value.empty() && o.default_value != "n-1" && !(o.name == "alpha"))
        CHECK_NOTHROW(e.create({{o.name, o.default_value}}));
    }
    for (const SweepDimension& d : e.frontier_sweep) CHECK(e.option(d.option) != nullptr);
    for (bool reduced : {false, true})
      for (const CodecOptions& point : e.frontier_grid(reduced)) CHECK_NOTHROW(e.create(point));
  }
}

TEST_CASE("registry: an option name means one thing across codecs", "[registry][options]") {
  std::map<std::string, std::pair<std::string, OptionKind>> seen;
  for (const CodecEntry& e : codec_registry())
    for (const OptionSpec& o : e.options) {
      auto [it, fresh] = seen.try_emplace(o.name, e.name, o.kind);
      INFO(o.name << ": " << it->second.first << " and " << e.name);
      CHECK(it->second.second == o.kind);
    }
  // `verify` is the trailer checksum (a decode option); bounded-rans' FK-verified steps are another name.
  for (const CodecEntry& e : codec_registry())
    if (const OptionSpec* v = e.option("verify")) CHECK(v->decode);
  CHECK(find_codec("bounded-rans").option("verify") == nullptr);
  CHECK(find_codec("bounded-rans").option("verify-bound") != nullptr);
}

TEST_CASE("registry: decoder choices resolve, and refuse what this build lacks", "[registry][decoder]") {
  std::size_t with_choice = 0;
  for (const CodecEntry& e : codec_registry()) {
    if (!e.decoder_choice) continue;
    ++with_choice;
    INFO(e.name);
    REQUIRE(!e.decoder_choice.paths.empty());
    CHECK(e.decoder_choice.paths.front() == "scalar");
    CHECK(e.decoder_choice.resolve("scalar") == "scalar");
    const std::string best = e.decoder_choice.resolve("auto");
    CHECK(std::find(e.decoder_choice.paths.begin(), e.decoder_choice.paths.end(), best) != e.decoder_choice.paths.end());
    // The `decoder` option offers exactly auto and the paths.
    REQUIRE(e.option("decoder"));
    std::vector<std::string> choices = {"auto"};
    choices.insert(choices.end(), e.decoder_choice.paths.begin(), e.decoder_choice.paths.end());
    CHECK(e.option("decoder")->choices == choices);
  }
  CHECK(with_choice >= 2);  // bapindex and bounded-rans
}

TEST_CASE("registry: a counting decoder counts the stream it is given", "[registry][traffic]") {
  const Motion m = read_amc(bap::test::data_file("02_03.amc").string(), read_asf(bap::test::data_file("02.asf").string()));
  std::size_t counted = 0;
  for (const CodecEntry& e : codec_registry()) {
    if (!e.count_traffic) continue;
    ++counted;
    INFO(e.name);
    const Encoded enc = e.create({})->encode(m);
    MotionMatrix out(m.frames(), m.dofs());
    const DecodeTraffic t = e.count_traffic(enc.bytes, out, e.name);
    CHECK(t.frames == static_cast<std::uint64_t>(m.frames()));
    CHECK(t.values == static_cast<std::uint64_t>(m.frames() * m.dofs()));
    CHECK(t.output_bytes_written >= 4 * t.values);  // every decoded float is written
    CHECK(t.stream_bytes_read > 0);
  }
  CHECK(counted >= 3);  // bapindex, mpeg4, mpeg4-fast
}
