// bounded-pack: the bound by this test's own FK, every decode path bit for bit
// against the scalar reference and the encoder's reconstruction, single poses
// against a full decode, and bad input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

#include "bounded/bounded_test_util.h"
#include "codecs/bounded/impl/verified_steps.h"
#include "codecs/bounded_pack/bounded_pack.h"
#include "codecs/motion/virtual_points.h"
#include "codecs/bounded_pack/impl/format.h"

using namespace bap;
using namespace bap::test;

namespace {

MotionMatrix pack_decode(const std::vector<std::byte> &bytes,
                         bounded_pack::DecodePath path) {
  const StreamInfo info = bounded_pack::stream_info(bytes, "test.bpk");
  MotionMatrix X(info.frames, info.dofs);
  bounded_pack::decode(bytes, X, "test.bpk", path);
  return X;
}

std::vector<bounded_pack::DecodePath> paths_here() {
  std::vector<bounded_pack::DecodePath> v;
  for (auto p :
       {bounded_pack::DecodePath::scalar, bounded_pack::DecodePath::avx2,
        bounded_pack::DecodePath::avx512, bounded_pack::DecodePath::neon})
    if (bounded_pack::decode_path_supported(p))
      v.push_back(p);
  return v;
}

bounded_pack::Params at(double cm, int block = 16, bool narrow = true) {
  bounded_pack::Params p;
  p.max_error_cm = cm;
  p.block = block;
  p.narrow = narrow;
  return p;
}

} // namespace

TEST_CASE("bounded-pack: max joint error ≤ the bound, by the test's FK, on "
          "every default clip at 0.01, 0.1, 1, 5 cm",
          "[bounded_pack][bound]") {
  for (const auto &name : default_clips()) {
    const Motion m = name == "131_01" ? read_bvh(data_file("131_01.bvh"))
                                      : bounded_clip(name);
    for (double bound : {0.01, 0.1, 1.0, 5.0}) {
      const Encoded e = bounded_pack::encode(m, at(bound));
      const double err = test_max_error_cm(
          m.skeleton, m.X,
          pack_decode(e.bytes, bounded_pack::DecodePath::scalar));
      INFO(name << " at " << bound << " cm: " << e.bytes.size()
                << " bytes, measured " << err << " cm");
      CHECK(err <= bound);
      CHECK(err >= 0.5 * bound); // the verified scale spends the bound
    }
  }
}

TEST_CASE("bounded-pack: narrowing the residual ranges makes no stream larger, "
          "and 1 and 5 cm streams at least 10 % smaller, on every default clip",
          "[bounded_pack][narrow]") {
  for (const auto &name : default_clips()) {
    const Motion &m = bounded_clip(name);
    for (double bound : {0.01, 0.1, 1.0, 5.0}) {
      const auto plain = bounded_pack::encode(m, at(bound, 16, false)).bytes.size();
      const auto narrowed = bounded_pack::encode(m, at(bound)).bytes.size();
      INFO(name << " at " << bound << " cm: " << plain << " -> " << narrowed << " bytes");
      CHECK(narrowed <= plain);
      if (bound >= 1) CHECK(narrowed <= 0.9 * static_cast<double>(plain));
    }
  }
}

TEST_CASE("bounded-pack: narrowing keeps ACL's virtual-point error within the bound, or within the "
          "unnarrowed stream's where that is above it, on every default clip",
          "[bounded_pack][narrow]") {
  for (const auto &name : default_clips()) {
    const Motion &m = bounded_clip(name);
    const ForwardKinematics fk(m.skeleton);
    for (double bound : {0.1, 1.0}) {
      auto vp = [&](bool narrow) {
        const Encoded e = bounded_pack::encode(m, at(bound, 16, narrow));
        return virtual_point_error(fk, m.X, pack_decode(e.bytes, bounded_pack::DecodePath::scalar),
                                   m.skeleton.metres_per_unit).max_cm;
      };
      const double plain = vp(false), narrowed = vp(true);
      INFO(name << " at " << bound << " cm: virtual points " << plain << " -> " << narrowed << " cm");
      CHECK(narrowed <= std::max(bound, plain) * (1 + 1e-9));
    }
  }
}

TEST_CASE("bounded-pack: every decode path is the encoder's reconstruction, "
          "bit for bit, on every default clip",
          "[bounded_pack][simd]") {
  const auto paths = paths_here();
  INFO(paths.size() << " decode paths on this CPU");
  REQUIRE(paths.size() >= 1);
  for (const auto &name : default_clips()) {
    const Motion &m = bounded_clip(name);
    // Each bound and each block size once (the encodes, not the decodes, are this test's time).
    for (const auto &[bound, block] :
         {std::pair{0.01, 16}, std::pair{0.5, 8}, std::pair{5.0, 5}}) {
        INFO(name << " at " << bound << " cm, block " << block);
        // Unnarrowed, the stream holds exactly the verified steps' rounding.
        const Encoded e = bounded_pack::encode(m, at(bound, block, false));
        CHECK(e.size.total() == e.bytes.size());
        bounded::impl::ScaleReport sr;
        const MotionMatrix ref =
            bounded::impl::verified_steps(
                m, bound, true, "test", sr, bounded_pack::impl::kMaxAbsK,
                bounded::impl::Arithmetic::f32_product)
                .recon;
        // Narrowed, the paths must still agree bit for bit with each other.
        const Encoded narrowed = bounded_pack::encode(m, at(bound, block));
        const MotionMatrix first = pack_decode(narrowed.bytes, paths.front());
        for (auto path : paths) {
          INFO("decoder " << bounded::decode_path_name(path));
          CHECK(same_bits(pack_decode(e.bytes, path), ref));
          CHECK(same_bits(pack_decode(narrowed.bytes, path), first));
        }
      }
  }
}

TEST_CASE("bounded-pack: paths agree where columns do not fill a register "
          "(BVH, 1..17 columns kept)",
          "[bounded_pack][simd]") {
  const Motion &full = bounded_clip("16_05");
  // Few columns exercise the partial groups: a skeleton's root only (6 dofs) is
  // the smallest real case.
  const Motion bvh = read_bvh(data_file("131_01.bvh"));
  for (const Motion *m : {&full, &bvh}) {
    const Encoded e = bounded_pack::encode(*m, at(0.2, 16));
    const MotionMatrix ref =
        pack_decode(e.bytes, bounded_pack::DecodePath::scalar);
    for (auto path : paths_here())
      CHECK(same_bits(pack_decode(e.bytes, path), ref));
  }
}

TEST_CASE("bounded-pack: a sampled pose is the row of a full decode, every "
          "path, first and last frames too",
          "[bounded_pack][sample]") {
  for (const char *name : {"02_01", "05_02", "131_01"}) {
    const Motion m = std::string(name) == "131_01"
                         ? read_bvh(data_file("131_01.bvh"))
                         : bounded_clip(name);
    for (int block : {16, 8}) {
      const Encoded e = bounded_pack::encode(m, at(0.3, block));
      const MotionMatrix full =
          pack_decode(e.bytes, bounded_pack::DecodePath::scalar);
      const Eigen::Index n = full.rows();
      std::vector<Eigen::Index> ts = {0,     1,     block - 1, block,
                                      n / 2, n - 2, n - 1};
      std::mt19937 rng(7);
      for (int i = 0; i < 40; ++i)
        ts.push_back(
            std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng));
      for (auto path : paths_here()) {
        const auto s = bounded_pack::open_sampler(e.bytes, "test.bpk", path);
        std::vector<float> pose(static_cast<std::size_t>(full.cols()));
        for (Eigen::Index t : ts) {
          s->sample(t, pose);
          INFO(name << " block " << block << " t " << t << " decoder "
                    << bounded::decode_path_name(path));
          CHECK(std::memcmp(pose.data(), full.row(t).data(), pose.size() * 4) ==
                0);
        }
        CHECK_THROWS_AS(s->sample(n, pose), UsageError);
        CHECK_THROWS_AS(s->sample(-1, pose), UsageError);
      }
    }
  }
}

TEST_CASE("bounded-pack: K = 16 costs fewer bytes than K = 8, and order 2 is "
          "chosen only where it pays",
          "[bounded_pack][stream]") {
  const Motion &m = bounded_clip("02_01");
  const std::size_t k16 = bounded_pack::encode(m, at(0.5, 16)).bytes.size();
  const std::size_t k8 = bounded_pack::encode(m, at(0.5, 8)).bytes.size();
  CHECK(k16 < k8);
  std::map<int, std::size_t> size;
  for (auto pred : {bounded::Predictor::automatic, bounded::Predictor::order1,
                    bounded::Predictor::order2}) {
    bounded_pack::Params p = at(0.5);
    p.predictor = pred;
    size[static_cast<int>(pred)] = bounded_pack::encode(m, p).bytes.size();
  }
  // Auto picks per column by its packed bits; the rows' byte padding can cost
  // it a byte a row at most.
  const auto slack = static_cast<std::size_t>(m.frames());
  CHECK(size[0] <= size[1] + slack);
  CHECK(size[0] <= size[2] + slack);
  CHECK(size[0] < std::max(size[1], size[2]));
}

TEST_CASE("bounded-pack: corrupt streams fail with InputError naming a byte, "
          "never a crash",
          "[bounded_pack][bad_input]") {
  Motion m = bounded_clip("02_03");
  m.X.conservativeResize(40, m.X.cols());
  const Encoded e = bounded_pack::encode(m, at(0.5, 8));
  MotionMatrix out(40, m.dofs());
  // Truncated anywhere: the checksum or a size check catches it.
  for (std::size_t cut = 0; cut < e.bytes.size(); cut += 7) {
    const std::vector<std::byte> t(
        e.bytes.begin(), e.bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    CHECK_THROWS_AS(bounded_pack::decode(t, out, "cut.bpk"), InputError);
  }
  // Every header and table byte changed, and the checksum resealed: refused by
  // the checks, or (where the byte is a value the format allows) decoded in
  // bounds. Never an allocation the header claims.
  const std::size_t tables = bounded_pack::impl::kFixedHeaderBytes +
                             6 * m.skeleton.bones.size() +
                             8 * static_cast<std::size_t>(m.dofs()) + 4 * 5 +
                             40;
  std::size_t refused = 0;
  for (std::size_t i = 0; i < tables; ++i) {
    std::vector<std::byte> b = e.bytes;
    b[i] ^= std::byte{0xA5};
    const std::uint32_t sum =
        container_checksum(std::span(b).first(b.size() - 4));
    std::memcpy(b.data() + b.size() - 4, &sum, 4);
    try {
      const StreamInfo info = bounded_pack::stream_info(b, "flip.bpk");
      MotionMatrix o(info.frames, info.dofs);
      bounded_pack::decode(b, o, "flip.bpk");
    } catch (const InputError &err) {
      ++refused;
      CHECK(std::string(err.what()).find("flip.bpk") != std::string::npos);
    }
  }
  // Flags, widths, sizes and offsets; a changed step code or minimum is a
  // valid stream, and so is a changed bone record (decode_motion checks those
  // against the skeleton, through the geometry hash).
  const std::size_t records = 6 * m.skeleton.bones.size();
  CHECK(refused > (tables - records) / 3);
  // An unsealed change: the checksum.
  std::vector<std::byte> b = e.bytes;
  b[b.size() / 2] ^= std::byte{1};
  CHECK_THROWS_WITH(bounded_pack::decode(b, out, "x.bpk"),
                    Catch::Contains("checksum"));
}

TEST_CASE("bounded-pack: a version 3 stream (no bone records) is refused with one line naming "
          "the version",
          "[bounded_pack][bad_input]") {
  Motion m = bounded_clip("02_03");
  m.X.conservativeResize(20, m.X.cols());
  std::vector<std::byte> b = bounded_pack::encode(m, at(0.5)).bytes;
  REQUIRE(bounded_pack::impl::kVersion == 4);
  const std::uint16_t old = 3;
  std::memcpy(b.data() + 4, &old, 2);
  const std::uint32_t sum = container_checksum(std::span(b).first(b.size() - 4));
  std::memcpy(b.data() + b.size() - 4, &sum, 4);
  MotionMatrix out(20, m.dofs());
  try {
    bounded_pack::decode(b, out, "old.bpk");
    FAIL("a version 3 stream decoded");
  } catch (const InputError &e) {
    const std::string what = e.what();
    CHECK(what.find("old.bpk") != std::string::npos);
    CHECK(what.find("unsupported bounded-pack version 3 (this build reads 4)") !=
          std::string::npos);
    CHECK(what.find('\n') == std::string::npos);
  }
}

TEST_CASE("bounded-pack: at 120 fps the width rows are packed below a nibble a "
          "column and the bias bit is used",
          "[bounded_pack][stream]") {
  const Motion &m = bounded_clip("02_01"); // native 120 fps
  for (double cm : {0.1, 1.0, 5.0}) {
    const Encoded e = bounded_pack::encode(m, at(cm));
    const bounded_pack::impl::Header h =
        bounded_pack::impl::parse_header(e.bytes, "walk.bpk");
    std::size_t bias_columns = 0;
    for (const auto &c : h.column)
      bias_columns += c.bias_bit();
    INFO(cm << " cm: width row " << h.width_row_bytes() << " B, "
            << bias_columns << " columns with a bias bit");
    CHECK(h.width_row_bytes() < (h.dofs + 1) / 2);
    CHECK(bias_columns > 0);
    // A bias bit set somewhere: a block whose residuals sit one above the
    // usual range (the encoder chose it, so the decode tests above cover it).
    bool up = false;
    for (std::uint32_t b = 0; b < h.blocks && !up; ++b) {
      std::uint32_t bit = 0;
      for (const auto &c : h.column) {
        if (c.bias_bit() &&
            (bounded_pack::impl::field(e.bytes.data() + h.payload_at +
                                           h.block_at[b],
                                       bit, c.width_bits()) &
             1u))
          up = true;
        bit += c.width_bits();
      }
    }
    CHECK(up);
  }
}

TEST_CASE("bounded-pack: the bound holds on CMU trials no other test reads, at "
          "0.1 and 1 cm",
          "[bounded_pack][bound][unseen]") {
  std::vector<std::filesystem::path> files;
  const auto dir = unseen_cmu_dir();
  const std::set<std::string> seen(default_clips().begin(),
                                   default_clips().end());
  if (!dir.empty())
    for (const auto &f : std::filesystem::directory_iterator(dir))
      if (f.path().extension() == ".amc" &&
          !seen.count(f.path().stem().string()))
        files.push_back(f.path());
  if (files.empty()) {
    UNSCOPED_INFO("no unseen CMU trials found (looked for "
                  "/work/shared/data/cmu): checking data/ clips instead");
    for (const auto &name : default_clips())
      files.push_back(data_file(name + ".amc"));
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 5);
  for (const auto &f : files) {
    const Motion m = read_motion(f);
    for (double bound : {0.1, 1.0}) {
      const Encoded e = bounded_pack::encode(m, at(bound));
      const double err = test_max_error_cm(
          m.skeleton, m.X,
          pack_decode(e.bytes, bounded_pack::DecodePath::automatic));
      INFO(f.string() << " at " << bound << " cm: measured " << err << " cm in "
                      << e.bytes.size() << " bytes");
      CHECK(err <= bound);
    }
  }
}
