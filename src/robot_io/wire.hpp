// Explicit byte order for the wire codecs. Every field is assembled from single bytes, never by
// casting the buffer to a struct, so the codecs do not depend on the host's byte order, struct
// padding or alignment. A packet's field list is written once, as a function template over the
// visitor (WireReader or WireWriter), so decoding and encoding cannot disagree on the layout.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "reldyn/robot_io/decode_status.hpp"

namespace reldyn::robot::wire {

enum class ByteOrder { little, big };

template <ByteOrder order, class Unsigned>
Unsigned load(const std::uint8_t* p) {
  Unsigned value = 0;
  for (std::size_t i = 0; i < sizeof(Unsigned); ++i) {
    const std::size_t byte = order == ByteOrder::little ? i : sizeof(Unsigned) - 1 - i;
    value = static_cast<Unsigned>(value | static_cast<Unsigned>(p[i]) << (8 * byte));
  }
  return value;
}

template <ByteOrder order, class Unsigned>
void store(Unsigned value, std::uint8_t* p) {
  for (std::size_t i = 0; i < sizeof(Unsigned); ++i) {
    const std::size_t byte = order == ByteOrder::little ? i : sizeof(Unsigned) - 1 - i;
    p[i] = static_cast<std::uint8_t>(value >> (8 * byte));
  }
}

// Reads fields in order. Reading past `size` never happens: it marks the packet truncated. The
// first problem found is kept (a non-finite float, an unknown enumerator); reading goes on, so
// the caller decides what a rejected packet is worth (nothing: decoders drop it).
template <ByteOrder order>
class WireReader {
 public:
  WireReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  void operator()(std::uint16_t& v) { v = take<std::uint16_t>(); }
  void operator()(std::uint32_t& v) { v = take<std::uint32_t>(); }
  void operator()(std::int32_t& v) {
    const auto bits = take<std::uint32_t>();
    std::memcpy(&v, &bits, sizeof v);
  }
  void operator()(float& v) {
    const auto bits = take<std::uint32_t>();
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) note(DecodeStatus::non_finite);
  }
  // Enumerations travel as uint16; `is_known(E)` (found by ADL) says which values exist.
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void operator()(E& v) {
    v = static_cast<E>(take<std::uint16_t>());
    if (!is_known(v)) note(DecodeStatus::invalid_value);
  }
  template <class T, std::size_t n>
  void operator()(std::array<T, n>& values) {
    for (T& v : values) (*this)(v);
  }
  void padding(std::size_t bytes) { advance(bytes); }

  std::size_t offset() const { return offset_; }
  DecodeStatus status() const { return status_; }

 private:
  template <class Unsigned>
  Unsigned take() {
    const std::size_t at = offset_;
    if (!advance(sizeof(Unsigned))) return 0;
    return load<order, Unsigned>(data_ + at);
  }
  bool advance(std::size_t bytes) {
    if (size_ - offset_ < bytes) {
      note(DecodeStatus::truncated);
      offset_ = size_;
      return false;
    }
    offset_ += bytes;
    return true;
  }
  void note(DecodeStatus problem) {
    if (status_ == DecodeStatus::ok) status_ = problem;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
  DecodeStatus status_ = DecodeStatus::ok;
};

// Writes fields in order into at most `capacity` bytes; `overflowed()` if they did not fit.
template <ByteOrder order>
class WireWriter {
 public:
  WireWriter(std::uint8_t* out, std::size_t capacity) : out_(out), capacity_(capacity) {}

  void operator()(std::uint16_t v) { put(v); }
  void operator()(std::uint32_t v) { put(v); }
  void operator()(std::int32_t v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof v);
    put(bits);
  }
  void operator()(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof v);
    put(bits);
  }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void operator()(E v) {
    put(static_cast<std::uint16_t>(v));
  }
  template <class T, std::size_t n>
  void operator()(const std::array<T, n>& values) {
    for (const T& v : values) (*this)(v);
  }
  void padding(std::size_t bytes) {
    for (std::size_t i = 0; i < bytes; ++i) put(std::uint8_t{0});
  }

  std::size_t offset() const { return offset_; }
  bool overflowed() const { return overflowed_; }

 private:
  template <class Unsigned>
  void put(Unsigned v) {
    if (overflowed_ || capacity_ - offset_ < sizeof(Unsigned)) {
      overflowed_ = true;
      return;
    }
    store<order>(v, out_ + offset_);
    offset_ += sizeof(Unsigned);
  }

  std::uint8_t* out_;
  std::size_t capacity_;
  std::size_t offset_ = 0;
  bool overflowed_ = false;
};

}  // namespace reldyn::robot::wire
