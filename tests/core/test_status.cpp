#include <gtest/gtest.h>
#include <Eigen/Core>

#include <cstring>
#include <string>

#include "accelcal/result.hpp"
#include "accelcal/status.hpp"
#include "accelcal/version.hpp"

namespace accelcal {
namespace {

TEST(Status, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kOk);
  EXPECT_STREQ(s.message(), "ok");
}

TEST(Status, CarriesCodeAndMessage) {
  Status s(StatusCode::kDataLoss, "blob CRC mismatch");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_STREQ(s.message(), "blob CRC mismatch");
  EXPECT_EQ(s, Status(StatusCode::kDataLoss, "other text"));
  EXPECT_NE(s, Status::Ok());
}

TEST(Status, EveryCodeHasAName) {
  for (int c = 0; c <= static_cast<int>(StatusCode::kInternal); ++c) {
    const char* name = to_string(static_cast<StatusCode>(c));
    EXPECT_STRNE(name, "unknown") << c;
    EXPECT_GT(std::strlen(name), 1u);
  }
}

TEST(Result, HoldsValue) {
  Result<int> r(42);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 42);
  EXPECT_TRUE(r.status().ok());
}

TEST(Result, HoldsError) {
  Result<int> r(Status(StatusCode::kRankDeficient, "poses span one plane"));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kRankDeficient);
  EXPECT_EQ(r.value_or(-1), -1);
}

TEST(Result, OkStatusWithoutValueBecomesInternal) {
  Result<int> r(Status::Ok());
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInternal);
}

TEST(Result, KeepsEigenAlignment) {
  using V = Eigen::Matrix<double, 4, 1>;
  Result<V> r(V(1, 2, 3, 4));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(&r.value()) % alignof(V), 0u);
  Result<V> copy = r;
  EXPECT_EQ(copy.value(), V(1, 2, 3, 4));
  Result<V> moved = std::move(copy);
  EXPECT_EQ(moved->sum(), 10.0);
}

TEST(Result, CopyAndAssignNonTrivial) {
  Result<std::string> a(std::string(100, 'x'));
  Result<std::string> b(Status(StatusCode::kUnavailable, "NACK"));
  b = a;
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->size(), 100u);
  a = Result<std::string>(Status(StatusCode::kInternal, "x"));
  EXPECT_FALSE(a.ok());
  EXPECT_EQ(b->size(), 100u);
}

TEST(Version, MatchesProject) {
  EXPECT_STREQ(kVersion, ACCELCAL_VERSION_STRING);
  EXPECT_EQ(ACCELCAL_VERSION_MAJOR, 0);
}

}  // namespace
}  // namespace accelcal
