// The FBA coder against an independent reference written here from the spec (ISO/IEC 14496-2 FBA
// adaptive arithmetic coder as codecs/mpeg4/FORMAT.md states it), and a property test over a
// million short segments: the segment end (padding under the stuffing rule) is where it broke.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "base/error.h"
#include "codecs/entropy/fba_coder.h"

using namespace bap;

namespace {

// A coded item: symbol `value` of an adaptive model over `alphabet` symbols (model index `model`),
// or, with model = -1, a byte under the static uniform 256-symbol model.
struct Item {
  int model;
  int value;
};
using Message = std::vector<std::vector<Item>>;  // frames of items

// ---- the reference: logical bits as a vector<int>, frequencies as counts, stuffing as a pass ----
class Reference {
 public:
  explicit Reference(const std::vector<int>& alphabets) {
    for (int a : alphabets) freq_.emplace_back(static_cast<std::size_t>(a), 1);
  }

  std::vector<std::uint8_t> code(const Message& msg) {
    for (const auto& frame : msg) {
      low_ = 0;
      high_ = 65535;
      follow_ = 0;
      for (const Item& it : frame) {
        if (it.model < 0) {
          // Uniform table, descending cumulative counts cum[i] = 256 − i: v owns [255 − v, 256 − v).
          interval(255 - it.value, 256 - it.value, 256);
        } else {
          std::vector<long>& f = freq_[static_cast<std::size_t>(it.model)];
          long below = 0, total = 0;  // symbol s owns [Σ_{i>s} f_i, Σ_{i≥s} f_i)
          for (std::size_t i = 0; i < f.size(); ++i) {
            total += f[i];
            if (static_cast<int>(i) > it.value) below += f[i];
          }
          interval(below, below + f[static_cast<std::size_t>(it.value)], total);
          if (total >= 16383)
            for (long& x : f) x = (x + 1) / 2;
          ++f[static_cast<std::size_t>(it.value)];
        }
      }
      // encoder_flush: one more pending bit, then 0 if low < q1 else 1.
      ++follow_;
      emit(low_ < 16384 ? 0 : 1);
    }
    // Stuffing over the logical bits, then logical zero padding (stuffed too) to a byte boundary.
    std::vector<int> phys;
    int run = 0;
    auto put = [&](int b) {
      phys.push_back(b);
      run = b ? 0 : run + 1;
      if (run == 22) {
        phys.push_back(1);
        run = 0;
      }
    };
    for (int b : logical_) put(b);
    while (phys.size() % 8) put(0);
    std::vector<std::uint8_t> bytes(phys.size() / 8, 0);
    for (std::size_t i = 0; i < phys.size(); ++i)
      bytes[i / 8] = static_cast<std::uint8_t>(bytes[i / 8] | (phys[i] << (7 - i % 8)));
    return bytes;
  }

 private:
  void emit(int b) {
    logical_.push_back(b);
    for (; follow_ > 0; --follow_) logical_.push_back(1 - b);
  }
  void interval(long lo, long hi, long total) {
    const long range = high_ - low_ + 1;
    high_ = low_ + (range * hi) / total - 1;
    low_ = low_ + (range * lo) / total;
    while (true) {
      if (high_ < 32768) {
        emit(0);
      } else if (low_ >= 32768) {
        emit(1);
        low_ -= 32768;
        high_ -= 32768;
      } else if (low_ >= 16384 && high_ < 49152) {
        ++follow_;
        low_ -= 16384;
        high_ -= 16384;
      } else {
        return;
      }
      low_ *= 2;
      high_ = 2 * high_ + 1;
    }
  }
  std::vector<std::vector<long>> freq_;
  std::vector<int> logical_;
  long low_ = 0, high_ = 65535, follow_ = 0;
};

std::vector<std::uint8_t> encode_under_test(fba::ModelSet& models, const Message& msg) {
  fba::Encoder enc;
  for (const auto& frame : msg) {
    for (const Item& it : frame) {
      if (it.model < 0)
        enc.encode_uniform_byte(static_cast<std::uint8_t>(it.value));
      else
        enc.encode(models[static_cast<std::size_t>(it.model)], it.value);
    }
    enc.end_frame();
  }
  std::vector<std::uint8_t> out;
  for (std::byte b : enc.finish()) out.push_back(std::to_integer<std::uint8_t>(b));
  return out;
}

Message decode_under_test(fba::ModelSet& models, const std::vector<std::uint8_t>& bytes, const Message& shape) {
  std::vector<std::byte> in;
  for (auto b : bytes) in.push_back(static_cast<std::byte>(b));
  const std::string file = "segment";
  fba::Decoder dec(in, file, 0);
  Message out(shape.size());
  for (std::size_t t = 0; t < shape.size(); ++t) {
    dec.begin_frame();
    for (const Item& it : shape[t])
      out[t].push_back({it.model, it.model < 0 ? dec.decode_uniform_byte()
                                               : dec.decode(models[static_cast<std::size_t>(it.model)])});
    dec.end_frame();
  }
  dec.finish();
  return out;
}

bool same(const Message& a, const Message& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t t = 0; t < a.size(); ++t) {
    if (a[t].size() != b[t].size()) return false;
    for (std::size_t i = 0; i < a[t].size(); ++i)
      if (a[t][i].value != b[t][i].value) return false;
  }
  return true;
}

std::string hex(const std::vector<std::uint8_t>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (auto x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}

struct Golden {
  std::vector<int> alphabets;
  Message msg;
  const char* bytes;  // from the reference, pinned so the reference itself cannot drift
};

std::vector<Golden> goldens() {
  std::vector<Golden> g;
  // Two binary frames.
  g.push_back({{2}, {{{0, 0}, {0, 1}, {0, 1}, {0, 0}}, {{0, 1}, {0, 1}}}, "9080"});
  // Two models and escaped raw bytes, as the mpeg4 payload uses them.
  g.push_back({{5, 300}, {{{0, 4}, {1, 150}, {-1, 0x00}, {-1, 0xFF}, {1, 0}}, {}, {{0, 2}, {1, 299}}}, "1999546ba60040"});
  // An empty frame alone: just the flush.
  g.push_back({{3}, {{}}, "40"});
  // Raw 0xFF bytes own the bottom 1/256: 8 zero bits each, so a 1 is stuffed inside the frame.
  g.push_back({{2}, {{{-1, 0xFF}, {-1, 0xFF}, {-1, 0xFF}}}, "00000220"});
  // Middle symbols keep the interval straddling q2: 20 pending bits, so the flush ends on "1" and a
  // long run of 0s that the padding completes to 22; a stuffed 1 lands in the padding.
  g.push_back({{3, 5, 7, 9}, {{{3, 4}, {1, 2}, {3, 4}, {0, 1}, {2, 3}, {2, 3}, {2, 2}}}, "800001"});
  return g;
}

}  // namespace

TEST_CASE("FBA coder output equals the spec reference on golden messages", "[entropy][fba]") {
  for (const Golden& g : goldens()) {
    const std::vector<std::uint8_t> ref = Reference(g.alphabets).code(g.msg);
    fba::ModelSet enc_models(g.alphabets), dec_models(g.alphabets);
    const std::vector<std::uint8_t> got = encode_under_test(enc_models, g.msg);
    INFO("golden " << g.bytes << " reference " << hex(ref) << " encoder " << hex(got));
    CHECK(hex(ref) == g.bytes);
    CHECK(hex(got) == g.bytes);
    CHECK(same(decode_under_test(dec_models, ref, g.msg), g.msg));
  }
}

TEST_CASE("FBA coder: a million random short segments round-trip bit-exact", "[entropy][fba][property]") {
  // Alphabets 2..4096; large ones drawn rarely, since the linear search and update cost O(alphabet).
  const std::vector<int> alphabets = {2, 3, 4, 5, 7, 9, 16, 31, 64, 100, 255, 256, 511, 1000, 2047, 4096};
  // The small models (alphabets ≤ 31) start fresh in every segment, like the mpeg4 payload's; the
  // large ones adapt across segments, in step in encoder and decoder.
  fba::ModelSet enc_models(alphabets), dec_models(alphabets);
  std::mt19937 rng(20261215);
  std::size_t padding_stuffed = 0, segments = 0, symbols = 0;
  for (; segments < 1'000'000; ++segments) {
    for (std::size_t k = 0; k < 10; ++k) {
      enc_models[k].reset();
      dec_models[k].reset();
    }
    // flat, skewed to the top or to the bottom of the table, or mostly the middle symbol (where
    // quantized residuals put 0): the last keeps the interval straddling q2 and piles up pending bits.
    const std::uint32_t style = rng() % 4;
    const int frames = 1 + static_cast<int>(rng() % 3);
    Message msg(static_cast<std::size_t>(frames));
    for (auto& f : msg) {
      const int n = static_cast<int>(rng() % 13);
      for (int i = 0; i < n; ++i) {
        const std::uint32_t pick = rng() % 128;
        if (pick == 0) {
          f.push_back({-1, static_cast<int>(rng() & 0xFF)});
          continue;
        }
        const int model = pick < 126 ? static_cast<int>(rng() % 10) : 10 + static_cast<int>(rng() % 6);
        const int a = alphabets[static_cast<std::size_t>(model)];
        int v = static_cast<int>(rng() % static_cast<std::uint32_t>(a));
        if (style == 1) v = std::min(a - 1, std::geometric_distribution<int>(0.5)(rng));
        if (style == 2) v = std::max(0, a - 1 - std::geometric_distribution<int>(0.5)(rng));
        if (style == 3 && rng() % 4) v = a / 2;
        f.push_back({model, v});
      }
      symbols += f.size();
    }
    fba::Encoder enc;
    for (const auto& frame : msg) {
      for (const Item& it : frame) {
        if (it.model < 0)
          enc.encode_uniform_byte(static_cast<std::uint8_t>(it.value));
        else
          enc.encode(enc_models[static_cast<std::size_t>(it.model)], it.value);
      }
      enc.end_frame();
    }
    const std::size_t stuffed_before = enc.stuffed_bits();
    std::vector<std::byte> bytes = enc.finish();
    padding_stuffed += enc.stuffed_bits() > stuffed_before;
    const std::string file = "segment";
    fba::Decoder dec(bytes, file, 0);
    bool ok = true;
    try {
      for (const auto& frame : msg) {
        dec.begin_frame();
        for (const Item& it : frame) {
          const int v = it.model < 0 ? dec.decode_uniform_byte() : dec.decode(dec_models[static_cast<std::size_t>(it.model)]);
          ok = ok && v == it.value;
        }
        dec.end_frame();
      }
      dec.finish();
    } catch (const InputError& e) {
      FAIL_CHECK("segment " << segments << ": " << e.what());
      ok = false;
    }
    if (!ok) {
      FAIL("segment " << segments << " of " << frames << " frames did not round-trip");
    }
  }
  INFO(segments << " segments, " << symbols << " symbols, " << padding_stuffed << " with a stuffed 1 in the padding");
  REQUIRE(segments == 1'000'000);
  REQUIRE(padding_stuffed > 0);  // the case that used to break is exercised
}
