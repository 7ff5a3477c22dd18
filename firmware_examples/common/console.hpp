// SPDX-License-Identifier: MIT
// Tiny console formatting on board::console_write (no stdio: newlib's printf
// buffers through malloc, and float printing would pull in double support).
#pragma once

#include <cstdint>

#include "board/board.hpp"

namespace accelcal_fw {

inline void print(const char* s) noexcept {
  board::console_write(s);
}

inline void print_uint(std::uint32_t v) noexcept {
  char buf[12];
  char* p = buf + sizeof buf - 1;
  *p = '\0';
  do {
    *--p = static_cast<char>('0' + v % 10U);
    v /= 10U;
  } while (v != 0);
  board::console_write(p);
}

inline void print_int(std::int32_t v) noexcept {
  if (v < 0) {
    print("-");
    print_uint(static_cast<std::uint32_t>(-(v + 1)) + 1U);
  } else {
    print_uint(static_cast<std::uint32_t>(v));
  }
}

/// A float with `decimals` digits after the point (|v| < 2^31), preceded by
/// a space. The digits beyond float's precision (~7 significant) are noise.
inline void print_fixed(float v, int decimals) noexcept {
  print(" ");
  if (!(v == v)) {
    print("nan");
    return;
  }
  if (v < 0.0F) {
    print("-");
    v = -v;
  }
  if (!(v < 2147483520.0F)) {
    print("inf");
    return;
  }
  std::uint32_t scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10U;
  auto ip = static_cast<std::uint32_t>(v);
  const float frac = v - static_cast<float>(ip);
  auto fp = static_cast<std::uint32_t>(frac * static_cast<float>(scale) + 0.5F);
  if (fp >= scale) {
    fp -= scale;
    ++ip;
  }
  print_uint(ip);
  if (decimals <= 0) return;
  char buf[12];
  buf[decimals + 1] = '\0';
  buf[0] = '.';
  for (int i = decimals; i >= 1; --i) {
    buf[i] = static_cast<char>('0' + fp % 10U);
    fp /= 10U;
  }
  print(buf);
}

}  // namespace accelcal_fw
