// The QCP search's fast path (one sort per clip, compacted per-FDF bucketing, block FK across
// frames with its own sincos) against a direct evaluation of every grid point written here:
// encode → decode with the real codec, then bap::ForwardKinematics and eq. 8 over every joint.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/block_fk.h"
#include "codecs/bapindex/impl/cached_fk.h"
#include "codecs/bapindex/qcp_search.h"
#include "codecs/bapindex/size_model.h"
#include "codecs/motion/resample.h"

using namespace bap;
using namespace bap::bapindex;

namespace {

struct Reference {
  double def = 0, max_error = 0;
  std::size_t file_bytes = 0;
};

// eq. 8 by the book: Σ over frames and all joints of ‖p − p̂‖, over n.
Reference reference_point(const Motion& mo, const ForwardKinematics& fk, const JointPositions& original,
                          const Params& p) {
  const Encoded e = encode(mo, p);
  const MotionMatrix X = test::decode_X(e, std::size_t(mo.frames()), std::size_t(mo.dofs()));
  const JointPositions q = fk.positions(X);
  Reference r;
  r.file_bytes = e.bytes.size();
  for (Eigen::Index i = 0; i < q.rows(); ++i)
    for (Eigen::Index j = 0; j < q.cols(); j += 3) {
      const double d = (original.block(i, j, 1, 3) - q.block(i, j, 1, 3)).norm();
      r.def += d;
      r.max_error = std::max(r.max_error, d);
    }
  r.def /= static_cast<double>(q.rows());
  return r;
}

// Double-precision FK of the same floats differs in its last bits; DEF sums ~10^4 distances of
// joints ~10^2 units away, so exact points (DEF 0 in exact arithmetic) read up to ~1e-13.
bool close(double fast, double ref) { return std::abs(fast - ref) <= 1e-9 * std::abs(ref) + 1e-12; }

// Every FDF 0..m × a few nd (nd_min, two between, one segment) for one clip and codec setting;
// checks each point and that the chosen point is the reference's minimum of M (eq. 9).
void check_grid(const Motion& mo, const Params& base, const std::string& what, std::vector<int> bits = {8}) {
  const std::size_t n = std::size_t(mo.frames());
  SearchOptions o;
  o.base = base;
  o.bits = std::move(bits);
  o.nd_min = std::min<int>(30, int(n) - 1);
  o.nd_step = std::max(1, (int(n) - 1 - o.nd_min) / 3);
  const SearchResult r = qcp_search(mo, o);
  const ForwardKinematics fk(mo.skeleton);
  const JointPositions original = fk.positions(mo.X);
  REQUIRE(r.grid.size() >= std::size_t(mo.dofs() + 1) * 2);
  // The reference's choice: the minimum of M over points whose real file fits, else the smallest T (ties: smaller M).
  const GridPoint* best = nullptr;
  const GridPoint* nearest = nullptr;
  double best_merit = 0, nearest_merit = 0;
  std::size_t mismatches = 0;
  for (const GridPoint& g : r.grid) {
    Params p = base;
    p.fdf = g.fdf;
    p.nd = g.nd;
    p.bits = g.bits;
    const Reference ref = reference_point(mo, fk, original, p);
    INFO(what << " FDF=" << g.fdf << " nd=" << g.nd << ": search DEF " << g.def << " max " << g.max_error
              << ", reference " << ref.def << " max " << ref.max_error);
    const bool ok = close(g.def, ref.def) && close(g.max_error, ref.max_error) &&
                    g.size_bytes + kFileOverheadBytes == ref.file_bytes;
    if (!ok) {
      ++mismatches;
      CHECK(close(g.def, ref.def));
      CHECK(close(g.max_error, ref.max_error));
      CHECK(g.size_bytes + kFileOverheadBytes == ref.file_bytes);
    }
    const double merit = double(g.size_bytes) * ref.def;  // eq. 9, γ = δ = 1
    if (ref.file_bytes <= r.budget_bytes &&  // feasible: the whole file fits (eq. 6 on real bytes)
        (!best || merit < best_merit || (merit == best_merit && g.size_bytes < best->size_bytes))) {
      best = &g;
      best_merit = merit;
    }
    if (!nearest || g.size_bytes < nearest->size_bytes ||
        (g.size_bytes == nearest->size_bytes && merit < nearest_merit)) {
      nearest = &g;
      nearest_merit = merit;
    }
  }
  INFO(what);
  CHECK(mismatches == 0);
  CHECK(r.feasible == (best != nullptr));
  if (!best) best = nearest;
  CHECK(r.best.fdf == best->fdf);
  CHECK(r.best.nd == best->nd);
  CHECK(r.best.bits == best->bits);
}

}  // namespace

TEST_CASE("the block FK's sincos is within an ulp of libm's, exact at multiples of 90°", "[bapindex][search]") {
  constexpr double kDeg = M_PI / 180.0;
  std::vector<double> deg;
  for (double a = -1000.0; a <= 1000.0; a += 0.37) deg.push_back(double(float(a)));
  for (double a : {0.0, 45.0, -45.0, 44.99999, 135.0, 1e-6, -1e-30, 359.99997, 12345.678}) deg.push_back(double(float(a)));
  while (deg.size() % impl::kFkLanes) deg.push_back(0.0);
  double worst = 0;
  for (std::size_t k = 0; k < deg.size(); k += impl::kFkLanes) {
    double s[impl::kFkLanes], c[impl::kFkLanes];
    impl::sincos_degrees(deg.data() + k, s, c);
    for (std::size_t l = 0; l < impl::kFkLanes; ++l) {
      // libm's argument deg·π/180 is itself rounded: allow its ulp on top of ours.
      const double tol = 2.5e-16 + std::abs(deg[k + l] * kDeg) * 1.2e-16;
      const double es = std::abs(s[l] - std::sin(deg[k + l] * kDeg)), ec = std::abs(c[l] - std::cos(deg[k + l] * kDeg));
      INFO(deg[k + l] << "°: sin " << s[l] << " cos " << c[l]);
      CHECK(es <= tol);
      CHECK(ec <= tol);
      worst = std::max({worst, es, ec});
    }
  }
  CHECK(worst > 0);  // it is a polynomial, not libm itself
  const double right[impl::kFkLanes] = {0, 90, 180, 270, -90, 360, -180, 720};
  double s[impl::kFkLanes], c[impl::kFkLanes];
  impl::sincos_degrees(right, s, c);
  const double want_s[] = {0, 1, 0, -1, -1, 0, 0, 0}, want_c[] = {1, 0, -1, 0, 0, 1, -1, 1};
  for (std::size_t l = 0; l < impl::kFkLanes; ++l) {
    CHECK(s[l] == want_s[l]);
    CHECK(c[l] == want_c[l]);
  }
}

TEST_CASE("every block FK path gives the same DEF bit for bit, and the reference FK's", "[bapindex][search]") {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 2.0f);
  for (const auto& name : test::default_clips()) {
    const Motion& mo = test::clip(name);
    if (!impl::CachedFk::supports(mo.skeleton)) continue;
    const impl::CachedFk cfk(mo.skeleton, mo.X);
    const ForwardKinematics fk(mo.skeleton);
    for (std::size_t fdf : {std::size_t(0), std::size_t(6), std::size_t(21), std::size_t(47)}) {
      MotionMatrix X = mo.X;
      for (Eigen::Index i = 0; i < X.rows(); ++i)
        for (Eigen::Index c = Eigen::Index(fdf); c < X.cols(); ++c) X(i, c) += noise(rng);
      const JointPositions a = fk.positions(mo.X), b = fk.positions(X);
      double ref = 0, ref_max = 0;
      for (Eigen::Index i = 0; i < a.rows(); ++i)
        for (Eigen::Index j = 0; j < a.cols(); j += 3) {
          const double d = (a.block(i, j, 1, 3) - b.block(i, j, 1, 3)).norm();
          ref += d;
          ref_max = std::max(ref_max, d);
        }
      impl::FkScratch scratch;
      const impl::FkError scalar = cfk.error(X.data(), fdf, DecoderPath::scalar, scratch);
      INFO(name << " FDF " << fdf);
      CHECK(scalar.sum == Approx(ref).epsilon(1e-11));
      CHECK(scalar.max == Approx(ref_max).epsilon(1e-11));
      for (DecoderPath p : {DecoderPath::avx2, DecoderPath::avx512}) {
        if (!impl::fk_path_supported(p)) continue;
        const impl::FkError e = cfk.error(X.data(), fdf, p, scratch);
        INFO(decoder_path_name(p));
        CHECK(e.sum == scalar.sum);
        CHECK(e.max == scalar.max);
      }
    }
  }
}

TEST_CASE("the block FK's shortcuts: D = I exact where a bone's axis is its parent's, leaves by position only",
          "[bapindex][search]") {
  // The DEF tests above run these paths: every default ASF skeleton has such bones and leaves.
  for (const auto& name : test::default_clips()) {
    const Motion& mo = test::clip(name);
    if (!impl::CachedFk::supports(mo.skeleton)) continue;
    const impl::CachedFk cfk(mo.skeleton, mo.X);
    const impl::FkModel& model = cfk.block_model();
    std::size_t same_axes = 0, leaves = 0;
    for (const Bone& b : mo.skeleton.bones) {
      const Eigen::Matrix3d C = euler_to_matrix(b.axis_deg, b.axis_order);
      const auto& parent = mo.skeleton.bones[std::size_t(std::max(b.parent, 0))];
      same_axes += b.parent < 0 ? C == Eigen::Matrix3d::Identity() : C == euler_to_matrix(parent.axis_deg, parent.axis_order);
      leaves += b.children.empty();
    }
    std::size_t identities = 0, model_leaves = 0;
    for (const impl::FkBone& b : model.bones) {
      identities += b.identity;
      model_leaves += !b.has_children;
      if (b.identity)
        for (int k = 0; k < 9; ++k) CHECK(b.D[k] == (k % 4 == 0 ? 1.0 : 0.0));
    }
    INFO(name);
    CHECK(same_axes > 0);
    CHECK(leaves > 0);
    CHECK(identities == same_axes);
    CHECK(model_leaves == leaves);
  }
}

TEST_CASE("the search's grid equals a direct evaluation on every default clip, at 33 fps and native", "[bapindex][search]") {
  for (const auto& name : test::default_clips()) {
    const Motion& native = test::clip(name);
    for (double fps : {0.0, 33.0}) {
      const Motion mo = fps > 0 ? resample(native, fps) : native;
      check_grid(mo, Params{}, name + (fps > 0 ? " @33" : " native"));
    }
  }
}

TEST_CASE("the search's grid equals a direct evaluation: closed loop, level order, b = 4 and 6, other tables", "[bapindex][search]") {
  const Motion mo = resample(test::clip("02_03"), 33.0);
  Params p;
  p.closed_loop = true;
  check_grid(mo, p, "closed loop");
  p = Params{};
  p.fdf_order = FdfOrder::level;
  check_grid(mo, p, "level order");
  p = Params{};
  p.lut = TableMode::mean;
  check_grid(mo, p, "mean table, b = 4, 6", {4, 6});
  p.lut = TableMode::weighted;
  check_grid(mo, p, "weighted table");
}
