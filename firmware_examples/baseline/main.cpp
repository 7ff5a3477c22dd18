// SPDX-License-Identifier: MIT
// The board code alone, for the size budget: the same startup, console and
// replayed I2C register file as the examples, with a main that reads the
// samples over the bus by hand and prints the raw counts. An example's cost
// is its size minus this image's.
#include <cstdint>

#include "board/board.hpp"
#include "common/console.hpp"

int app_main() {
  board::init();
  std::uint8_t id = 0;
  auto& bus = board::accel_bus();
  const std::chrono::microseconds timeout{20000};
  if (!bus.read_registers(0x00, &id, 1, timeout).ok() || id != 0xE5) return 1;
  const std::uint8_t measure = 0x08;
  if (!bus.write_registers(0x2D, &measure, 1, timeout).ok()) return 1;
  std::uint32_t n = 0;
  while (!board::input_exhausted()) {
    std::uint8_t source = 0;
    if (!bus.read_registers(0x30, &source, 1, timeout).ok()) return 1;
    if ((source & 0x80U) == 0) continue;
    std::uint8_t b[6];
    if (!bus.read_registers(0x32, b, 6, timeout).ok()) return 1;
    accelcal_fw::print_int(static_cast<std::int16_t>(b[0] | (b[1] << 8)));
    accelcal_fw::print("\n");
    ++n;
  }
  accelcal_fw::print("samples ");
  accelcal_fw::print_uint(n);
  accelcal_fw::print("\n");
  return 0;
}
