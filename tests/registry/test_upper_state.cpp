// Every codec's decode, on every decoder path this CPU runs, returns with a clean upper vector state
// (tests/upper_state.h). A dirty one is charged to whatever SSE code runs next in the thread: in the
// tables and duet workers, the next cell's decode (mpeg4 1.6x slower after a BAP-Indexing scalar
// decode, docs/results/duet.md).
#include <catch2/catch.hpp>

#include "base/error.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "test_data.h"
#include "upper_state.h"

using namespace bap;

#if BAP_ARCH_X86_64
TEST_CASE("registry: every decode leaves the upper vector state clean", "[registry][decoder]") {
  if (!test::have_xinuse()) {
    WARN("this CPU or OS has no XGETBV(1): the upper state is not checked");
    return;
  }
  const Motion m = read_amc(test::data_file("02_03.amc").string(), read_asf(test::data_file("02.asf").string()));
  std::size_t decodes = 0;
  for (const CodecEntry& e : codec_registry()) {
    std::vector<CodecOptions> paths = {{}};
    if (e.decoder_choice)
      for (const auto& p : e.decoder_choice.paths) {
        try {
          if (e.decoder_choice.resolve(p) == p) paths.push_back({{"decoder", p}});
        } catch (const UsageError&) {  // this CPU lacks it
        }
      }
    for (const CodecOptions& o : paths) {
      const auto codec = e.create(o);
      INFO(e.name << (o.empty() ? std::string() : " decoder " + o.begin()->second));
      const Encoded enc = codec->encode(m);
      MotionMatrix out(m.frames(), m.dofs());
      test::clear_upper_state();
      codec->decode(enc.bytes, out, e.name);
      const std::uint64_t in_use = test::xinuse();
      CHECK((in_use & test::kUpperState) == 0);
      ++decodes;
    }
  }
  CHECK(decodes > codec_registry().size());  // some codecs on several paths
}
#endif
