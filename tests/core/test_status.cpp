// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>
#include <Eigen/Core>

#include <cstring>
#include <string>

#include "accelcal/result.hpp"
#include "accelcal/status.hpp"
#include "accelcal/try.hpp"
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

// ACCELCAL_TRY: a failure returns at once, with its code and message; an ok
// lets the function go on; the expression is evaluated exactly once.
Status step(int* calls, StatusCode code) {
  ++*calls;
  return code == StatusCode::kOk ? Status() : Status(code, "step failed");
}
Result<int> counted(int* calls, bool fail) {
  ++*calls;
  if (fail) return Status(StatusCode::kUnavailable, "no ACK");
  return 7;
}
Status two_steps(int* calls, StatusCode first, StatusCode second) {
  ACCELCAL_TRY(step(calls, first));
  ACCELCAL_TRY(step(calls, second));
  return Status();
}
Result<int> doubled(int* calls, bool fail) {
  ACCELCAL_TRY_ASSIGN(const int v, counted(calls, fail));
  ACCELCAL_TRY(step(calls, StatusCode::kOk));
  return 2 * v;
}

TEST(Try, ReturnsTheFirstFailureAndEvaluatesOnce) {
  int calls = 0;
  EXPECT_TRUE(two_steps(&calls, StatusCode::kOk, StatusCode::kOk).ok());
  EXPECT_EQ(calls, 2);
  calls = 0;
  const Status st = two_steps(&calls, StatusCode::kDeadlineExceeded, StatusCode::kOk);
  EXPECT_EQ(st.code(), StatusCode::kDeadlineExceeded);
  EXPECT_STREQ(st.message(), "step failed");
  EXPECT_EQ(calls, 1);
}

TEST(Try, AssignTakesTheValueOrReturnsTheStatusInAResult) {
  int calls = 0;
  const Result<int> r = doubled(&calls, false);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 14);
  EXPECT_EQ(calls, 2);
  calls = 0;
  const Result<int> failed = doubled(&calls, true);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(calls, 1);
}

TEST(Version, MatchesProject) {
  EXPECT_STREQ(kVersion, ACCELCAL_VERSION_STRING);
  EXPECT_EQ(ACCELCAL_VERSION_MAJOR, 0);
}

}  // namespace
}  // namespace accelcal
