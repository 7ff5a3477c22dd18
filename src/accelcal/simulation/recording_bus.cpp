// SPDX-License-Identifier: MIT
#include "accelcal/simulation/recording_bus.hpp"

#include <utility>

namespace accelcal::simulation {

bool operator==(const BusCall& a, const BusCall& b) {
  return a.write == b.write && a.first == b.first && a.n == b.n && (!a.write || a.data == b.data);
}

bool operator!=(const BusCall& a, const BusCall& b) {
  return !(a == b);
}

std::ostream& operator<<(std::ostream& os, const BusCall& c) {
  os << (c.write ? "write 0x" : "read 0x") << std::hex << static_cast<int>(c.first) << std::dec
     << " n=" << c.n;
  if (c.write) {
    for (std::uint8_t b : c.data) os << " 0x" << std::hex << static_cast<int>(b) << std::dec;
  }
  return os;
}

Status RecordingBus::do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                                       std::chrono::microseconds timeout) noexcept {
  last_ = inner_.read_registers(first, out, n, timeout);
  // A failed read leaves `out` unspecified: nothing worth keeping.
  record(false, first, last_.ok() ? out : nullptr, n, timeout);
  return last_;
}

Status RecordingBus::do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                                        std::chrono::microseconds timeout) noexcept {
  last_ = inner_.write_registers(first, data, n, timeout);
  record(true, first, data, n, timeout);
  return last_;
}

void RecordingBus::record(bool write, std::uint8_t first, const std::uint8_t* bytes, std::size_t n,
                          std::chrono::microseconds timeout) noexcept {
  if (keep_ != Keep::kAll) return;
  BusCall c;
  c.write = write;
  c.first = first;
  c.n = n;
  if (bytes != nullptr) c.data.assign(bytes, bytes + n);
  c.timeout = timeout;
  c.code = last_.code();
  calls.push_back(std::move(c));
}

}  // namespace accelcal::simulation
