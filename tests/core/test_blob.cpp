// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "accelcal/blob.hpp"
#include "accelcal/crc32.hpp"

namespace accelcal {
namespace {

TEST(Crc32, KnownValues) {
  const char* check = "123456789";
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(check);
  EXPECT_EQ(crc32(bytes, 9), 0xCBF43926U);
  EXPECT_EQ(crc32(bytes, 0), 0U);
  // In pieces, as a stream arrives.
  EXPECT_EQ(crc32(bytes + 4, 5, crc32(bytes, 4)), 0xCBF43926U);
  static_assert(crc32(nullptr, 0) == 0U, "usable at compile time");
}

Axis1Params<double> params1() {
  return {1.00607, -0.07524};
}
Axis2Params<double> params2() {
  return {0.998446, -0.130315, -0.0532607, 1.005995, -0.066487, 0.1332223};
}
Axis3Correction<double> params3() {
  Axis3Correction<double> c;
  c.C << 1.01, 0.02, -0.01, 0.015, 0.98, 0.03, -0.02, 0.01, 1.03;
  c.b << 0.05, -0.1, 0.2;
  return c;
}

std::vector<std::uint8_t> blob_of(int axes) {
  std::vector<std::uint8_t> out(kBlobMaxSize, 0xEE);
  Result<std::size_t> n = Status(StatusCode::kInternal, "unset");
  if (axes == 1) n = encode_blob(params1(), out.data(), out.size());
  if (axes == 2) n = encode_blob(params2(), out.data(), out.size());
  if (axes == 3) n = encode_blob(params3(), out.data(), out.size());
  EXPECT_TRUE(n.ok());
  out.resize(*n);
  return out;
}

TEST(Blob, SizesAndLayout) {
  EXPECT_EQ(blob_size(1), 20U);
  EXPECT_EQ(blob_size(2), 36U);
  EXPECT_EQ(blob_size(3), 60U);
  EXPECT_EQ(blob_size(0), 0U);
  EXPECT_EQ(blob_size(4), 0U);
  std::array<std::uint8_t, 20> b{};
  ASSERT_TRUE(encode_blob(Axis1Params<float>{1.0F, -2.0F}, b.data(), b.size()).ok());
  const std::uint8_t head[] = {'A',  'C',  'A',  'L',  20,   0,
                               1,    1,    0x00, 0x00, 0x80, 0x3F,  // 1.0f little-endian
                               0x00, 0x00, 0x00, 0xC0};             // -2.0f
  EXPECT_EQ(std::memcmp(b.data(), head, sizeof head), 0);
  const std::uint32_t crc = crc32(b.data(), 16);
  EXPECT_EQ(b[16], crc & 0xFFU);
  EXPECT_EQ(b[19], crc >> 24);
}

TEST(Blob, RoundTrips) {
  const auto b1 = blob_of(1);
  const auto p1 = decode_axis1_blob(b1.data(), b1.size());
  ASSERT_TRUE(p1.ok()) << p1.status().message();
  EXPECT_EQ(p1->a, static_cast<float>(params1().a));
  EXPECT_EQ(p1->b, static_cast<float>(params1().b));

  const auto b2 = blob_of(2);
  const auto p2 = decode_axis2_blob(b2.data(), b2.size());
  ASSERT_TRUE(p2.ok());
  const auto t2 = params2();
  EXPECT_EQ(p2->a_x, static_cast<float>(t2.a_x));
  EXPECT_EQ(p2->b_x, static_cast<float>(t2.b_x));
  EXPECT_EQ(p2->alpha, static_cast<float>(t2.alpha));
  EXPECT_EQ(p2->a_z, static_cast<float>(t2.a_z));
  EXPECT_EQ(p2->b_z, static_cast<float>(t2.b_z));
  EXPECT_EQ(p2->beta, static_cast<float>(t2.beta));

  const auto b3 = blob_of(3);
  const auto p3 = decode_axis3_blob(b3.data(), b3.size());
  ASSERT_TRUE(p3.ok());
  EXPECT_EQ(p3->C, params3().C.cast<float>());
  EXPECT_EQ(p3->b, params3().b.cast<float>());

  const auto info = inspect_blob(b3.data(), b3.size());
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->axes, 3);
  EXPECT_EQ(info->version, 1);
  EXPECT_EQ(info->size, 60U);
}

TEST(Blob, TrailingBytesAreIgnored) {
  auto b = blob_of(2);
  b.resize(128, 0xFF);  // the rest of an erased flash page
  EXPECT_TRUE(decode_axis2_blob(b.data(), b.size()).ok());
}

TEST(Blob, EverySingleBitFlipIsRefused) {
  for (int axes = 1; axes <= 3; ++axes) {
    const auto good = blob_of(axes);
    for (std::size_t byte = 0; byte < good.size(); ++byte) {
      for (int bit = 0; bit < 8; ++bit) {
        auto bad = good;
        bad[byte] = static_cast<std::uint8_t>(bad[byte] ^ (1U << bit));
        const auto r = inspect_blob(bad.data(), bad.size());
        ASSERT_FALSE(r.ok()) << "axes " << axes << " byte " << byte << " bit " << bit;
        ASSERT_EQ(r.status().code(), StatusCode::kDataLoss) << r.status().message();
      }
    }
  }
}

TEST(Blob, EveryTruncationIsRefused) {
  for (int axes = 1; axes <= 3; ++axes) {
    const auto good = blob_of(axes);
    for (std::size_t n = 0; n < good.size(); ++n) {
      const auto r = inspect_blob(good.data(), n);
      ASSERT_EQ(r.status().code(), StatusCode::kDataLoss) << "length " << n;
    }
  }
  EXPECT_EQ(inspect_blob(nullptr, 60).status().code(), StatusCode::kDataLoss);
}

// Rewrites a header byte and re-seals the CRC: an intact blob that is not ours.
std::vector<std::uint8_t> resealed(std::vector<std::uint8_t> b, std::size_t at, std::uint8_t v) {
  b[at] = v;
  const std::uint32_t crc = crc32(b.data(), b.size() - 4);
  for (int i = 0; i < 4; ++i)
    b[b.size() - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  return b;
}

TEST(Blob, ForeignAndNewerBlobsAreRefused) {
  const auto good = blob_of(1);
  const auto magic = resealed(good, 0, 'X');
  EXPECT_EQ(inspect_blob(magic.data(), magic.size()).status().code(), StatusCode::kDataLoss);
  const auto newer = resealed(good, 6, 2);
  EXPECT_EQ(inspect_blob(newer.data(), newer.size()).status().code(), StatusCode::kUnsupported);
  EXPECT_EQ(decode_axis1_blob(newer.data(), newer.size()).status().code(),
            StatusCode::kUnsupported);
  const auto v0 = resealed(good, 6, 0);
  EXPECT_EQ(inspect_blob(v0.data(), v0.size()).status().code(), StatusCode::kUnsupported);
  const auto four = resealed(good, 7, 4);
  EXPECT_EQ(inspect_blob(four.data(), four.size()).status().code(), StatusCode::kUnsupported);
  const auto mismatch = resealed(good, 7, 3);  // says 3 axes but holds 2 floats
  EXPECT_EQ(inspect_blob(mismatch.data(), mismatch.size()).status().code(), StatusCode::kDataLoss);
  // A non-finite parameter, correctly sealed.
  auto nan = good;
  nan[11] = 0x7F;
  nan[10] = 0xC0;
  nan = resealed(nan, 8, nan[8]);
  EXPECT_EQ(inspect_blob(nan.data(), nan.size()).status().code(), StatusCode::kDataLoss);
  // An erased EEPROM.
  const std::vector<std::uint8_t> erased(64, 0xFF);
  EXPECT_EQ(inspect_blob(erased.data(), erased.size()).status().code(), StatusCode::kDataLoss);
  // Valid, but for another axis count.
  const auto b3 = blob_of(3);
  EXPECT_EQ(decode_axis1_blob(b3.data(), b3.size()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(decode_axis2_blob(b3.data(), b3.size()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(decode_axis3_blob(good.data(), good.size()).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(Blob, EncodeRefusesWhatItCannotStore) {
  std::array<std::uint8_t, 60> b{};
  EXPECT_EQ(encode_blob(params1(), b.data(), 19).status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(encode_blob(params3(), b.data(), 59).status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(encode_blob(params1(), nullptr, 60).status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(encode_blob(Axis1Params<double>{1e300, 0.0}, b.data(), b.size()).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(encode_blob(Axis1Params<double>{std::nan(""), 0.0}, b.data(), b.size()).status().code(),
            StatusCode::kInvalidArgument);
  auto c = params3();
  c.b(2) = HUGE_VAL;
  EXPECT_EQ(encode_blob(c, b.data(), b.size()).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace accelcal
