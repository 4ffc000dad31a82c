// bapbench encode / decode: any registered codec, chosen by --codec (encode) or by the stream's magic (decode).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "codecs/bapindex/bapindex.h"
#include "codecs/codec.h"
#include "codecs/common/atomic_file.h"
#include "codecs/common/error.h"
#include "codecs/motion/euler.h"
#include "codecs/motion/metrics.h"

namespace bap::cli {
namespace {

struct EncodeArgs {
  MotionArgs motion;
  std::string codec = "bapindex";
  std::string out;
  // Codec options: each is passed on only when given, so codecs keep their own defaults.
  std::map<std::string, std::string> values;
  std::map<std::string, bool> flags;
  bool euler_continuity = false;
};

void run_encode(const EncodeArgs& a) {
  const CodecEntry& entry = find_codec(a.codec);
  CodecOptions opts;
  for (const auto& [k, v] : a.values)
    if (!v.empty()) opts[k] = v;
  for (const auto& [k, on] : a.flags)
    if (on) opts[k] = "1";
  auto codec = entry.create(opts);
  Motion m = a.motion.load();
  // The codec sees the continuous triples; DEF and max error compare against the motion as read.
  const Motion coded = a.euler_continuity ? euler_continuous(m) : m;
  auto t0 = std::chrono::steady_clock::now();
  Encoded enc = codec->encode(coded);
  auto t1 = std::chrono::steady_clock::now();
  write_file_atomic(a.out, enc.bytes);
  MotionMatrix back(m.frames(), m.dofs());
  codec->decode(enc.bytes, back, a.out);
  Distortion d = distortion(m, back);
  const double raw = 4.0 * static_cast<double>(m.frames() * m.dofs());
  fmt::print("{} → {} ({} {})\n", m.source, a.out, entry.name, codec->describe());
  fmt::print("frames {} at {} fps, m = {}\n", m.frames(), m.fps, m.dofs());
  fmt::print("size   {} bytes (header {}, tables {}, float columns {}, payload {}, trailer {})\n", enc.bytes.size(),
             enc.size.header, enc.size.tables, enc.size.float_columns, enc.size.payload, enc.size.trailer);
  fmt::print("ratio  {:.4f} of raw {} bytes ({:.2f}:1)\n", static_cast<double>(enc.bytes.size()) / raw,
             static_cast<std::size_t>(raw), raw / static_cast<double>(enc.bytes.size()));
  for (const auto& line : codec->encode_report(coded)) fmt::print("{}\n", line);
  fmt::print("DEF    {:.6f} units ({:.4f} cm), eq. 8\n", d.def, d.def_cm());
  fmt::print("max    {:.6f} units ({:.4f} cm) per joint; p99 {:.4f} cm; RMS {:.4f} cm\n", d.max_error, d.max_cm(),
             d.p99_cm(), d.rms_cm());
  fmt::print("time   {:.3f} ms to encode (steady_clock, one run)\n",
             std::chrono::duration<double, std::milli>(t1 - t0).count());
}

struct DecodeArgs {
  std::string in, out, asf, levels = "clamp:6";
  std::string decoder;  // bapindex and bounded-rans streams: the decoder loop; empty: auto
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
  CodecOptions options;
  std::string loop;  // what decoded it, for the summary line
  if (codec.name == "bapindex") {
    const bapindex::DecoderPath p = bapindex::resolve_decoder_path(bapindex::parse_decoder_path(
        a.decoder.empty() ? "auto" : a.decoder));  // UsageError when this CPU lacks it
    options.emplace("decoder", bapindex::decoder_path_name(p));
    loop = fmt::format(", decoder {}", bapindex::decoder_path_name(p));
  } else if (codec.name == "bounded-rans" && !a.decoder.empty()) {
    options.emplace("decoder", a.decoder);  // its entry checks the value and this CPU
    loop = fmt::format(", decoder {}", a.decoder);
  } else if (!a.decoder.empty()) {
    throw UsageError(fmt::format(
        "--decoder: {} is a {} stream; only bapindex and bounded-rans streams have a decoder choice", a.in, codec.name));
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

const Registration encode_reg(
    "encode", "encode a motion with a codec; prints the size, ratio, DEF and max error",
    [](CLI::App& sub) {
      auto a = std::make_shared<EncodeArgs>();
      a->motion.add(sub);
      std::string names;
      for (const auto& e : codec_registry()) names += (names.empty() ? "" : ", ") + e.name;
      sub.add_option("--codec", a->codec, "codec: " + names)->type_name("NAME")->capture_default_str();
      sub.add_option("-o,--out,--output", a->out, "encoded file to write")->type_name("FILE")->required();
      // The value's type from the codecs' OptionDoc (INT, FLOAT, MODE...); shared names agree.
      auto value = [&](const std::string& key, const std::string& help) {
        std::string type = "VALUE";
        for (const auto& e : codec_registry())
          for (const auto& d : e.options)
            if (d.name == key && !d.type.empty()) type = d.type == "FLAG" ? "0|1" : d.type;
        sub.add_option("--" + key, a->values[key], help)->type_name(type);
      };
      auto flag = [&](const std::string& key, const std::string& help) { sub.add_flag("--" + key, a->flags[key], help); };
      // bapindex
      value("fdf", "bapindex: leading columns kept as float32 (FDF)");
      value("bits", "bapindex: index bits b, 1..16");
      value("nd", "bapindex: rows of d per segment (default: all)");
      value("lut", "bapindex: table mode selective | mean | weighted");
      value("alpha", "bapindex: eq. 1 weight exponent for --lut weighted");
      value("rqt", "bapindex: resolution term M (default 10000)");
      flag("closed-loop", "bapindex: index against the reconstructed previous row");
      flag("unwrap", "bapindex: unwrap Euler angles across ±180° before differencing");
      sub.add_flag("--euler-continuity", a->euler_continuity,
                   "before encoding, give each frame the Euler triple nearest the previous frame's that keeps the "
                   "pose (±360°, (a+180°, 180°−b, c+180°)); any codec");
      flag("pack", "bapindex: bit-pack the indices (b bits each)");
      value("fdf-order", "bapindex: which columns are the first FDF: file (ASF order, default) | level");
      value("decoder", "bapindex: decoder loop scalar | avx2 | avx512 | auto (default)");
      // mpeg4
      value("step", "mpeg4: quantizer step q (default 16)");
      value("iframe", "mpeg4: an I-frame every K frames (default: only the first)");
      value("bqp", "mpeg4: step = BQP × bap_pred_scale[I]: B, B:I or B:I0,I1,... (one index per column)");
      value("translation-unit", "mpeg4: integer unit of root translations (default 1e-5)");
      // bounded-rans (--nd is shared with bapindex)
      value("max-error", "bounded-rans: guaranteed max joint error in cm (default 0.5)");
      value("predictor", "bounded-rans: auto | 1 | 2 (default auto)");
      value("verify", "bounded-rans: 1 = FK-verified step scale (default), 0 = analytic bound only");
      sub.callback([a] { run_encode(*a); });
    },
    30);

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
                                sub.add_option("--decoder", a->decoder,
                                               "bapindex, bounded-rans: decoder loop scalar | avx2 | avx512 | auto "
                                               "(default: the widest this CPU runs; all give the same output)")
                                    ->type_name("NAME");
                                a->length_unit.add(sub);
                                sub.callback([a] { run_decode(*a); });
                              },
                              31);

}  // namespace
}  // namespace bap::cli
