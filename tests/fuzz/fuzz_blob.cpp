// SPDX-License-Identifier: MIT
// Fuzz harness: the calibration blob decoder (include/accelcal/blob.hpp).
//
// Any bytes, as a flash page may hold: inspect_blob and the three decoders
// agree (a blob inspect refuses, every decoder refuses with the same code;
// a valid one decodes for its own axis count only), a decoded blob holds
// finite parameters and re-encodes to the same bytes, from float and from
// double, as apply's blob <-> JSON conversion does. Core only.
//
// The first byte chooses the mode: odd = write the correct CRC over the
// rest where its size field says, so the fuzzer reaches the checks behind
// the CRC (version, axes, size, finiteness) without having to forge one.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "accelcal/blob.hpp"
#include "accelcal/crc32.hpp"
#include "fuzz_check.hpp"

namespace ac = accelcal;

namespace {

// The encoder writes exactly the first info.size bytes of `data`.
template <typename Params>
void check_reencodes(const Params& p, const std::uint8_t* data, std::size_t size) {
  std::uint8_t out[ac::kBlobMaxSize];
  std::memset(out, 0xEE, sizeof out);
  const ac::Result<std::size_t> n = ac::encode_blob(p, out, sizeof out);
  FUZZ_CHECK(n.ok());
  FUZZ_CHECK(*n == size);
  FUZZ_CHECK(std::memcmp(out, data, size) == 0);
}

void check_blob(const std::uint8_t* data, std::size_t size) {
  const ac::Result<ac::BlobInfo> info = ac::inspect_blob(data, size);
  const auto d1 = ac::decode_axis1_blob(data, size);
  const auto d2 = ac::decode_axis2_blob(data, size);
  const auto d3 = ac::decode_axis3_blob(data, size);
  if (!info.ok()) {
    const ac::StatusCode code = info.status().code();
    FUZZ_CHECK(code == ac::StatusCode::kDataLoss || code == ac::StatusCode::kUnsupported);
    FUZZ_CHECK(!d1.ok() && d1.status().code() == code);
    FUZZ_CHECK(!d2.ok() && d2.status().code() == code);
    FUZZ_CHECK(!d3.ok() && d3.status().code() == code);
    return;
  }
  const int axes = info->axes;
  FUZZ_CHECK(info->version == ac::kBlobVersion);
  FUZZ_CHECK(axes >= 1 && axes <= 3);
  FUZZ_CHECK(info->size == ac::blob_size(axes) && info->size <= size);
  FUZZ_CHECK(d1.ok() == (axes == 1) && d2.ok() == (axes == 2) && d3.ok() == (axes == 3));
  for (const ac::Status& s : {d1.status(), d2.status(), d3.status()}) {
    FUZZ_CHECK(s.ok() || s.code() == ac::StatusCode::kInvalidArgument);
  }
  // Cut anywhere inside, it is no longer a blob; trailing bytes do not matter.
  FUZZ_CHECK(!ac::inspect_blob(data, info->size - 1).ok());
  FUZZ_CHECK(ac::inspect_blob(data, info->size).ok());

  if (axes == 1) {
    const ac::Axis1Params<float> p = *d1;
    FUZZ_CHECK(std::isfinite(p.a) && std::isfinite(p.b));
    check_reencodes(p, data, info->size);
    check_reencodes(ac::Axis1Params<double>{static_cast<double>(p.a), static_cast<double>(p.b)},
                    data, info->size);
  } else if (axes == 2) {
    const ac::Axis2Params<float> p = *d2;
    for (float v : {p.a_x, p.b_x, p.alpha, p.a_z, p.b_z, p.beta}) FUZZ_CHECK(std::isfinite(v));
    check_reencodes(p, data, info->size);
    const auto d = [](float v) { return static_cast<double>(v); };
    check_reencodes(
        ac::Axis2Params<double>{d(p.a_x), d(p.b_x), d(p.alpha), d(p.a_z), d(p.b_z), d(p.beta)},
        data, info->size);
  } else {
    const ac::Axis3Correction<float> c = *d3;
    FUZZ_CHECK(c.C.allFinite() && c.b.allFinite());
    check_reencodes(c, data, info->size);
    check_reencodes(ac::Axis3Correction<double>{c.C.cast<double>(), c.b.cast<double>()}, data,
                    info->size);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_blob(data, size);
  if (size == 0) return 0;
  // A copy of exactly the rest, so ASan catches a read past its end.
  std::vector<std::uint8_t> blob(data + 1, data + size);
  if ((data[0] & 1U) != 0 && blob.size() >= ac::kBlobHeaderSize + ac::kBlobCrcSize) {
    const std::size_t declared =
        static_cast<std::size_t>(blob[4]) | (static_cast<std::size_t>(blob[5]) << 8);
    if (declared >= ac::kBlobHeaderSize + ac::kBlobCrcSize && declared <= blob.size()) {
      const std::uint32_t crc = ac::crc32(blob.data(), declared - ac::kBlobCrcSize);
      for (std::size_t i = 0; i < 4; ++i) {
        blob[declared - ac::kBlobCrcSize + i] = static_cast<std::uint8_t>(crc >> (8 * i));
      }
    }
  }
  check_blob(blob.data(), blob.size());
  return 0;
}
