// bapbench decode: a stream back to AMC or BVH, its codec chosen by the stream's magic; the codec's
// decode options (its decoder loop, for one) as flags.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>

#include "bench/cli/codec_option_args.h"
#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "base/error.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"

namespace bap::cli {
namespace {

struct DecodeArgs {
  std::string in, out, asf, levels = "clamp:6";
  CodecOptionArgs options;  // the stream's codec's decode options (--decoder, --verify)
  LengthUnitArg length_unit;
};

bool has_extension(const std::string& path, const char* ext) {
  const std::string e = std::filesystem::path(path).extension().string();
  return e.size() == std::strlen(ext) && std::equal(e.begin(), e.end(), ext, [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == y;
         });
}

void run_decode(const DecodeArgs& a) {
  auto bytes = read_binary_file(a.in, kDefaultMaxFileBytes);
  if (a.asf.empty())
    throw UsageError("decode needs the skeleton the stream was encoded for: pass --skeleton SKELETON.asf|.bvh");
  // A BVH file carries its skeleton in its HIERARCHY; its motion is not used.
  const bool bvh = has_extension(a.asf, ".bvh");
  ReadOptions ro;
  a.length_unit.apply(ro, bvh, a.asf);
  Skeleton s = bvh ? read_bvh(a.asf, ro).skeleton : read_asf(a.asf, ro);
  const CodecEntry& codec = codec_for_stream(bytes, a.in);
  CodecOptions options = a.options.for_codec(codec);
  (void)OptionValues(codec.name, codec.options, options);  // every value checked before the decoder is resolved
  std::string loop;  // what decoded it, for the summary line
  if (codec.decoder_choice) {
    // UsageError when this CPU lacks the loop asked for.
    options["decoder"] = codec.decoder_choice.resolve(options.count("decoder") ? options["decoder"] : "auto");
    loop = fmt::format(", decoder {}", options["decoder"]);
  }
  Motion m = decode_motion(bytes, a.in, s, LevelMap::parse(a.levels), options);
  if (has_extension(a.out, ".bvh"))
    write_bvh(a.out, m);
  else if (bvh)
    throw UsageError("a BVH skeleton decodes to BVH: give -o OUT.bvh");
  else
    write_amc(a.out, m);
  fmt::print("{} → {}: {} frames × {} dof at {} fps ({}{})\n", a.in, a.out, m.frames(), m.dofs(), m.fps, codec.name,
             loop);
}

const Registration decode_reg("decode", "decode a .bai / .m4b / .m4f stream back to AMC (ASF skeleton) or BVH",
                              [](CLI::App& sub) {
                                auto a = std::make_shared<DecodeArgs>();
                                sub.add_option("file", a->in, "encoded stream")->required()->type_name("FILE")->check(existing_file());
                                sub.add_option("-o,--out,--output", a->out, "AMC or BVH (.bvh) to write")
                                    ->type_name("FILE")
                                    ->required();
                                sub.add_option("--skeleton,--asf", a->asf,
                                               "the skeleton it was encoded for: an ASF, or a BVH file's HIERARCHY "
                                               "(--asf is an alias)")
                                    ->type_name("FILE")->check(existing_file());
                                sub.add_option("--levels", a->levels, "depth → level map (as for encode)")
                                    ->type_name("MODE");
                                a->options.add(sub, true);
                                a->length_unit.add(sub);
                                sub.callback([a] { run_decode(*a); });
                              },
                              31);

}  // namespace
}  // namespace bap::cli
