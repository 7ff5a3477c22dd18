// SPDX-License-Identifier: MIT
// Fuzz harness: the tool's device-spec and simulated-fault parsers
// (tools/accelcal/device.cpp), which take --device and --sim-faults text.
//
// The input up to the first NUL is a device spec, the rest a fault list.
// Neither parser throws; a refusal says why; an accepted spec is one the
// contract allows (an I2C address 0x08..0x77, an SPI clock the chip takes,
// no SPI for the MPU-6050), describe() works on it, and written back in the
// contract's form it parses to the same spec. An accepted fault list holds
// only values that mean "from then on" (>= 0), never "never" (-1).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "accelcal/drivers/adxl345.hpp"
#include "accelcal/drivers/lis3dh.hpp"
#include "device.hpp"
#include "fuzz_check.hpp"

namespace tool = accelcal::tool;
using accelcal::ChipId;
using Kind = tool::DeviceSpec::Kind;

namespace {

std::string spec_text(const tool::DeviceSpec& s) {
  const std::string chip = accelcal::to_string(s.chip);
  switch (s.kind) {
    case Kind::kSim: return "sim:" + chip;
    case Kind::kI2c: return chip + ":i2c:" + s.path + ":" + std::to_string(s.address);
    case Kind::kSpi: return chip + ":spi:" + s.path + ":" + std::to_string(s.spi_hz);
  }
  return "";
}

void check_spec(const std::string& text) {
  std::string why;
  const auto spec = tool::parse_device_spec(text, &why);
  if (!spec) {
    FUZZ_CHECK(!why.empty());
    return;
  }
  FUZZ_CHECK(why.empty());
  const ChipId chip = spec->chip;
  FUZZ_CHECK(chip == ChipId::kAdxl345 || chip == ChipId::kMpu6050 || chip == ChipId::kLis3dh);
  switch (spec->kind) {
    case Kind::kSim: FUZZ_CHECK(spec->path.empty()); break;
    case Kind::kI2c:
      FUZZ_CHECK(!spec->path.empty() && spec->path.find(':') == std::string::npos);
      FUZZ_CHECK(spec->address >= 0x08 && spec->address <= 0x77);
      break;
    case Kind::kSpi: {
      FUZZ_CHECK(!spec->path.empty() && spec->path.find(':') == std::string::npos);
      FUZZ_CHECK(chip != ChipId::kMpu6050);
      const std::uint32_t max_hz = chip == ChipId::kAdxl345 ? accelcal::adxl345_reg::kSpiMaxHz
                                                            : accelcal::lis3dh_reg::kSpiMaxHz;
      FUZZ_CHECK(spec->spi_hz >= 1000 && spec->spi_hz <= max_hz);
      break;
    }
  }
  FUZZ_CHECK(!tool::describe(*spec).empty());
  std::string why_again;
  const auto again = tool::parse_device_spec(spec_text(*spec), &why_again);
  FUZZ_CHECK(again.has_value());
  FUZZ_CHECK(again->kind == spec->kind && again->chip == spec->chip);
  FUZZ_CHECK(again->path == spec->path && again->address == spec->address);
  FUZZ_CHECK(again->spi_hz == spec->spi_hz);
}

// One fault item alone: accepted means its field now holds a value from
// which the fault acts (>= 0); the defaults (-1) mean "never".
void check_fault_item(const std::string& item) {
  std::string why;
  const auto f = tool::parse_sim_faults(item, &why);
  if (!f) {
    FUZZ_CHECK(!why.empty());
    return;
  }
  const std::string kind = item.substr(0, item.find(':'));
  const auto at = [](double t) { return std::isfinite(t) && t >= 0.0; };
  if (kind == "nack") {
    FUZZ_CHECK(f->nack_from_transaction >= 0);
  } else if (kind == "nack-burst") {
    FUZZ_CHECK(f->nack_mid_burst_from >= 0);
  } else if (kind == "hang") {
    FUZZ_CHECK(at(f->hang_at_s));
  } else if (kind == "reset") {
    FUZZ_CHECK(at(f->reset_at_s));
  } else if (kind == "drdy-dead") {
    FUZZ_CHECK(at(f->drdy_dead_at_s));
  } else if (kind == "stuck") {
    FUZZ_CHECK(at(f->stuck_at_s));
  } else {
    FUZZ_CHECK(kind == "identity" && f->wrong_identity >= 0 && f->wrong_identity <= 0xFF);
  }
}

// The whole list is accepted exactly when each item is.
void check_faults(const std::string& text) {
  std::string why;
  const bool whole = tool::parse_sim_faults(text, &why).has_value();
  if (text.empty()) {
    FUZZ_CHECK(whole);
    return;
  }
  bool each = true;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    std::string item_why;
    each = each && tool::parse_sim_faults(item, &item_why).has_value() && !item.empty();
    if (!item.empty()) check_fault_item(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  FUZZ_CHECK(whole == each);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = text.find('\0');
  check_spec(text.substr(0, nul));
  check_faults(nul == std::string::npos ? std::string() : text.substr(nul + 1));
  return 0;
}
