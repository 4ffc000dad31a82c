#pragma once
// Little-endian byte writing and bounds-checked reading for the binary containers.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "base/error.h"

namespace bap {

static_assert(std::endian::native == std::endian::little, "containers are little-endian; add byte swaps for BE hosts");

// An unchecked little-endian load for decoder hot loops whose bounds were checked up front.
template <class T>
  requires std::is_arithmetic_v<T>
inline T load_le(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

class ByteWriter {
 public:
  template <class T>
    requires std::is_arithmetic_v<T>
  void put(T v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void put_bytes(std::span<const std::byte> b) { bytes_.insert(bytes_.end(), b.begin(), b.end()); }
  std::size_t size() const { return bytes_.size(); }
  std::vector<std::byte>& bytes() { return bytes_; }
  std::vector<std::byte> take() { return std::move(bytes_); }

 private:
  std::vector<std::byte> bytes_;
};

// Every read checks the remaining length first and throws InputError naming the byte offset.
class ByteReader {
 public:
  ByteReader(std::span<const std::byte> data, std::string file) : data_(data), file_(std::move(file)) {}

  template <class T>
    requires std::is_arithmetic_v<T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::span<const std::byte> get_bytes(std::size_t n, const char* what) {
    need(n, what);
    auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  void need(std::size_t n, const char* what) const {
    if (n > data_.size() - pos_)
      throw InputError::at_byte(file_, pos_,
                                std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
                                    std::to_string(data_.size() - pos_) + " left");
  }
  [[noreturn]] void fail(const std::string& reason) const { throw InputError::at_byte(file_, pos_, reason); }
  [[noreturn]] void fail_at(std::size_t offset, const std::string& reason) const {
    throw InputError::at_byte(file_, offset, reason);
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  void seek(std::size_t p) { pos_ = p <= data_.size() ? p : data_.size(); }
  std::span<const std::byte> data() const { return data_; }
  const std::string& file() const { return file_; }

 private:
  std::span<const std::byte> data_;
  std::string file_;
  std::size_t pos_ = 0;
};

}  // namespace bap
