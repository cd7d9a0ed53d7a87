#pragma once
// Byte order, independent of the host: little-endian encoding into a byte buffer (the binary
// writers: LAS, the map file) and loads of little- and big-endian values from raw bytes (the
// readers: LAS, the map file, PCD binary data, the geoid grid). Internal header, never installed.

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace gnssray {

/// The value of type T (trivially copyable) stored in byte order `order` at p (any alignment).
template <typename T, std::endian order>
T loadOrdered(const void* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native != order) {
    auto* b = reinterpret_cast<unsigned char*>(&v);
    std::reverse(b, b + sizeof(T));
  }
  return v;
}

/// The value of type T stored little-endian at p (LAS, the map file, PCD binary data).
template <typename T>
T loadLittle(const void* p) {
  return loadOrdered<T, std::endian::little>(p);
}

/// The value of type T stored big-endian at p (the NOAA .gtx geoid grids).
template <typename T>
T loadBig(const void* p) {
  return loadOrdered<T, std::endian::big>(p);
}

/// Appends a value of type T little-endian to `out`.
template <typename T>
void appendLittle(std::string& out, T v) {
  if constexpr (std::endian::native == std::endian::big) {
    auto* b = reinterpret_cast<unsigned char*>(&v);
    std::reverse(b, b + sizeof(T));
  }
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class LeBytes {
public:
  void u8(std::uint8_t v) { m_b.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void i32(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4); }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    put(bits, 4);
  }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    put(bits, 8);
  }
  /// A fixed-size character field, NUL-padded (truncated if longer).
  void text(const std::string& s, std::size_t size) {
    for (std::size_t n = 0; n < size; ++n) {
      m_b.push_back(n < s.size() ? static_cast<std::uint8_t>(s[n]) : 0);
    }
  }
  void zeros(std::size_t n) { m_b.insert(m_b.end(), n, 0); }
  /// The LAS header's file creation date: day of the year (1 = January 1) then year, both u16, today (UTC).
  void lasCreationDate() {
    const auto now = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
    const std::chrono::year_month_day ymd(now);
    const auto jan1 = std::chrono::sys_days(ymd.year() / std::chrono::January / 1);
    u16(static_cast<std::uint16_t>((now - jan1).count() + 1));
    u16(static_cast<std::uint16_t>(static_cast<int>(ymd.year())));
  }
  void raw(const std::string& s) { m_b.insert(m_b.end(), s.begin(), s.end()); }
  void raw(const std::vector<std::uint8_t>& b) { m_b.insert(m_b.end(), b.begin(), b.end()); }
  const std::vector<std::uint8_t>& data() const { return m_b; }
  void clear() { m_b.clear(); }

private:
  void put(std::uint64_t v, int n) {
    for (int k = 0; k < n; ++k) {
      m_b.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
    }
  }
  std::vector<std::uint8_t> m_b;
};

} // namespace gnssray
