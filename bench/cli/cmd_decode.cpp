// bapbench decode: a stream back to AMC or BVH, its codec chosen by the stream's magic; the codec's
// decode options (its decoder loop, for one) as flags.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <span>

#include "bench/cli/codec_option_args.h"
#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"

namespace bap::cli {
namespace {

struct DecodeArgs {
  std::string in, out, asf, levels = "clamp:6";
  CodecOptionArgs options;  // the stream's codec's decode options (--decoder, --verify)
  LengthUnitArg length_unit;
  bool retarget = false;
};

bool has_extension(const std::string& path, const char* ext) {
  const std::string e = std::filesystem::path(path).extension().string();
  return e.size() == std::strlen(ext) && std::equal(e.begin(), e.end(), ext, [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == y;
         });
}

void run_decode(const DecodeArgs& a) {
  if (a.asf.empty())
    throw UsageError("decode needs the skeleton the stream was encoded for: pass --skeleton SKELETON.asf|.bvh");
  // A BVH file carries its skeleton in its HIERARCHY; its motion is not used.
  const bool bvh = has_extension(a.asf, ".bvh");
  const bool to_stdout = a.out == "-";
  const bool bvh_out = to_stdout ? bvh : has_extension(a.out, ".bvh");
  if (bvh && !bvh_out) throw UsageError("a BVH skeleton decodes to BVH: give -o OUT.bvh (or -)");
  const LevelMap levels = LevelMap::parse(a.levels);
  if (!to_stdout) check_output_file(a.out, "-o");
  auto bytes = a.in == "-" ? read_stdin_binary(kDefaultMaxFileBytes) : read_binary_file(a.in, kDefaultMaxFileBytes);
  const std::string name = a.in == "-" ? std::string("<stdin>") : a.in;
  ReadOptions ro;
  a.length_unit.apply(ro, bvh, a.asf);
  Skeleton s = bvh ? read_bvh(a.asf, ro).skeleton : read_asf(a.asf, ro);
  const CodecEntry& codec = codec_for_stream(bytes, name);
  CodecOptions options = a.options.for_codec(codec);
  (void)OptionValues(codec.name, codec.options, options);  // every value checked before the decoder is resolved
  std::string loop;  // what decoded it, for the summary line
  if (codec.decoder_choice) {
    // UsageError when this CPU lacks the loop asked for.
    options["decoder"] = codec.decoder_choice.resolve(options.count("decoder") ? options["decoder"] : "auto");
    loop = fmt::format(", decoder {}", options["decoder"]);
  }
  DecodeCheck check;
  check.retarget = a.retarget;
  Motion m = decode_motion(bytes, name, s, levels, options, &check);
  const std::string text = bvh_out ? format_bvh(m) : format_amc(m);
  if (to_stdout)
    write_stdout(std::as_bytes(std::span(text.data(), text.size())));
  else
    write_file_atomic(a.out, text);
  std::FILE* say = to_stdout ? stderr : stdout;
  if (!check.warning.empty()) fmt::print(stderr, "bapbench: {}: {}\n", name, check.warning);
  fmt::print(say, "{} → {}: {} frames × {} dof at {} fps ({}{})\n", name, a.out, m.frames(), m.dofs(), m.fps, codec.name,
             loop);
}

const Registration decode_reg("decode", "decode any codec's stream (found by its magic) back to AMC (ASF skeleton) or BVH",
                              [](CLI::App& sub) {
                                auto a = std::make_shared<DecodeArgs>();
                                sub.add_option("file", a->in, "encoded stream (- reads stdin)")->required()->type_name("FILE")->check(existing_file("FILE", true));
                                sub.add_option("-o,--out,--output", a->out, "AMC or BVH (.bvh) to write (- writes stdout: BVH for a BVH skeleton)")
                                    ->type_name("FILE")
                                    ->required();
                                sub.add_option("--skeleton,--asf", a->asf,
                                               "the skeleton it was encoded for: an ASF, or a BVH file's HIERARCHY "
                                               "(--asf is an alias)")
                                    ->type_name("FILE")->check(existing_file("--skeleton"));
                                sub.add_option("--levels", a->levels, "depth → level map (as for encode)")
                                    ->type_name("MODE");
                                a->options.add(sub, true);
                                a->length_unit.add(sub);
                                sub.add_flag("--retarget", a->retarget,
                                             "decode onto a skeleton of other bone lengths or axes than the stream's "
                                             "(bounded codecs: their max-error bound then no longer applies)");
                                sub.callback([a] { run_decode(*a); });
                              },
                              31);

}  // namespace
}  // namespace bap::cli
