// SPDX-License-Identifier: MIT
// GpioDataReady: spec parsing, and its handling of every libgpiod outcome
// through a fake GpiodApi; then the real libgpiod (v1 or v2, whichever this
// build uses) failing on this machine, which has no GPIO chips.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <utility>

#include "accelcal/linux/gpio_data_ready.hpp"
#include "opened.hpp"

namespace accelcal::linux_drivers {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using ::testing::HasSubstr;
using testing::Opened;

struct FakeGpiodState {
  int open_result = 0;
  unsigned lines = 54;
  int request_result = 0;
  std::deque<int> wait_results;  // empty: 0 (timeout)
  int read_result = 0;
  std::uint64_t next_timestamp = 1000;
  // records
  std::string opened_chip;
  bool opened_by_label = false;
  unsigned requested_offset = 0;
  std::string consumer;
  std::chrono::nanoseconds last_wait{-1};
  int closes = 0;
};

class FakeGpiod final : public GpiodApi {
 public:
  explicit FakeGpiod(FakeGpiodState* s) : s_(s) {}
  int open_chip(const std::string& chip, bool by_label) noexcept override {
    s_->opened_chip = chip;
    s_->opened_by_label = by_label;
    return s_->open_result;
  }
  unsigned num_lines() noexcept override { return s_->lines; }
  std::string chip_label() override { return "pinctrl-rp1"; }
  std::string chip_path() override { return "/dev/gpiochip0"; }
  int request_rising_edges(unsigned offset, const char* consumer) noexcept override {
    s_->requested_offset = offset;
    s_->consumer = consumer;
    return s_->request_result;
  }
  int wait(std::chrono::nanoseconds timeout) noexcept override {
    s_->last_wait = timeout;
    if (s_->wait_results.empty()) return 0;
    const int r = s_->wait_results.front();
    s_->wait_results.pop_front();
    return r;
  }
  int read_event(std::uint64_t* ts) noexcept override {
    if (s_->read_result < 0) return s_->read_result;
    *ts = s_->next_timestamp++;
    return 0;
  }
  void close() noexcept override { ++s_->closes; }
  std::string version() override { return "fake"; }

 private:
  FakeGpiodState* s_;
};

class GpioTest : public ::testing::Test {
 protected:
  FakeGpiodState state;
  GpioDataReady line{std::make_unique<FakeGpiod>(&state)};
};

TEST(GpioLineSpec, ParsesPathAndLabel) {
  Expected<GpioLineSpec> spec = parse_gpio_line_spec("/dev/gpiochip0:17");
  ASSERT_TRUE(spec.ok()) << spec.error().message();
  EXPECT_EQ(spec->chip, "/dev/gpiochip0");
  EXPECT_EQ(spec->offset, 17u);
  EXPECT_FALSE(spec->by_label());
  spec = parse_gpio_line_spec("pinctrl-rp1:4");
  ASSERT_TRUE(spec.ok()) << spec.error().message();
  EXPECT_EQ(spec->chip, "pinctrl-rp1");
  EXPECT_EQ(spec->offset, 4u);
  EXPECT_TRUE(spec->by_label());
  // The last ':' splits, so a label with a colon still works.
  spec = parse_gpio_line_spec("gpio-brcmstb@107d508500:x:0");
  ASSERT_TRUE(spec.ok()) << spec.error().message();
  EXPECT_EQ(spec->chip, "gpio-brcmstb@107d508500:x");
}

TEST(GpioLineSpec, RefusesMalformedAndSaysWhy) {
  for (const char* bad : {"", "17", ":17", "pinctrl-rp1:", "chip:1x", "chip:-1", "chip:99999"}) {
    const Expected<GpioLineSpec> spec = parse_gpio_line_spec(bad);
    ASSERT_FALSE(spec.ok()) << bad;
    EXPECT_EQ(spec.error().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(spec.error().message(), HasSubstr(std::string("'") + bad + "'"));
    EXPECT_THAT(spec.error().message(), HasSubstr("expected CHIP:LINE, e.g. /dev/gpiochip0:17"));
  }
  EXPECT_THAT(parse_gpio_line_spec("chip:1x").error().message(), HasSubstr("not a number"));
  EXPECT_THAT(parse_gpio_line_spec("chip:99999").error().message(), HasSubstr("too large"));
}

TEST_F(GpioTest, AFailedOpenReportsThroughItsErrorNotLastError) {
  // last_error() is the story of a failed wait_edge() (a core Status cannot
  // carry one); open() hands its own back.
  state.open_result = -ENOENT;
  const Expected<void> opened = line.open({"pinctrl-rp1", 17});
  ASSERT_FALSE(opened.ok());
  EXPECT_THAT(opened.error().message(), HasSubstr("gpiodetect"));
  EXPECT_EQ(line.last_error(), "");
}

TEST_F(GpioTest, OpensByLabelAndRequestsRisingEdges) {
  ASSERT_TRUE(Opened(line.open({"pinctrl-rp1", 17})));
  EXPECT_TRUE(line.is_open());
  EXPECT_EQ(state.opened_chip, "pinctrl-rp1");
  EXPECT_TRUE(state.opened_by_label);
  EXPECT_EQ(state.requested_offset, 17u);
  EXPECT_EQ(state.consumer, "accelcal");
  EXPECT_EQ(line.describe(), "gpio pinctrl-rp1 line 17");
}

TEST_F(GpioTest, OpensByPath) {
  ASSERT_TRUE(Opened(line.open({"/dev/gpiochip0", 4}, "accelcal-test")));
  EXPECT_FALSE(state.opened_by_label);
  EXPECT_EQ(state.consumer, "accelcal-test");
}

TEST_F(GpioTest, NoSuchLabel) {
  state.open_result = -ENOENT;
  const Expected<void> s = line.open({"pinctrl-rp1", 17});
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable);
  EXPECT_STREQ(s.status().message(), "gpio: no such chip");
  EXPECT_THAT(s.error().message(), HasSubstr("no GPIO chip labelled 'pinctrl-rp1'"));
  EXPECT_THAT(s.error().message(), HasSubstr("gpiodetect"));
  EXPECT_FALSE(line.is_open());
}

TEST_F(GpioTest, PermissionDeniedNamesTheGpioGroup) {
  state.open_result = -EACCES;
  const Expected<void> opened = line.open({"/dev/gpiochip0", 17});
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(opened.error().message(), HasSubstr("GPIO chip /dev/gpiochip0: permission denied"));
  EXPECT_THAT(opened.error().message(), HasSubstr("'gpio' group"));
}

TEST_F(GpioTest, NotAGpioChip) {
  state.open_result = -ENOTTY;
  const Expected<void> opened = line.open({"/dev/null", 0});
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(opened.error().message(), HasSubstr("/dev/null is not a GPIO chip"));
}

TEST_F(GpioTest, OffsetBeyondTheChip) {
  state.lines = 54;
  const Expected<void> opened = line.open({"/dev/gpiochip0", 54});
  EXPECT_EQ(opened.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(opened.error().message(), HasSubstr("the chip has 54 lines (0-53)"));
  EXPECT_GE(state.closes, 1);
}

TEST_F(GpioTest, LineInUse) {
  state.request_result = -EBUSY;
  const Expected<void> opened = line.open({"/dev/gpiochip0", 17});
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(opened.error().message(), HasSubstr("line in use"));
  EXPECT_FALSE(line.is_open());
}

TEST_F(GpioTest, WaitBeforeOpenIsAPreconditionFailure) {
  EXPECT_EQ(line.wait_edge(milliseconds(1)).code(), StatusCode::kFailedPrecondition);
}

TEST_F(GpioTest, EdgeTimeoutAndErrors) {
  ASSERT_TRUE(Opened(line.open({"pinctrl-rp1", 17})));
  state.wait_results = {1, 0, -EIO, 1};
  EXPECT_TRUE(line.wait_edge(milliseconds(10)).ok());
  EXPECT_EQ(state.last_wait, std::chrono::milliseconds(10));
  EXPECT_EQ(line.last_edge_ns(), 1000u);

  EXPECT_EQ(line.wait_edge(milliseconds(10)).code(), StatusCode::kDeadlineExceeded);
  EXPECT_THAT(line.last_error(), HasSubstr("no rising edge within 10000 us"));

  EXPECT_EQ(line.wait_edge(milliseconds(10)).code(), StatusCode::kUnavailable);
  EXPECT_THAT(line.last_error(), HasSubstr("EIO"));

  state.read_result = -EIO;
  EXPECT_EQ(line.wait_edge(milliseconds(10)).code(), StatusCode::kUnavailable);
  EXPECT_THAT(line.last_error(), HasSubstr("reading the edge event failed"));
}

TEST_F(GpioTest, TimeoutsAreClamped) {
  ASSERT_TRUE(Opened(line.open({"pinctrl-rp1", 17})));
  EXPECT_EQ(line.wait_edge(microseconds(-5)).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(state.last_wait.count(), 0);
  EXPECT_EQ(line.wait_edge(microseconds::max()).code(), StatusCode::kDeadlineExceeded);
  EXPECT_GT(state.last_wait.count(), 0);  // no overflow to a negative wait
}

// ---- the real libgpiod: no chips here, so every open fails cleanly ---------

TEST(GpioReal, NoChipAtPath) {
  GpioDataReady line;
  const Expected<void> s = line.open({"/dev/gpiochip-accelcal-test-none", 17});
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(s.error().message(), HasSubstr("no GPIO chip /dev/gpiochip-accelcal-test-none"));
  EXPECT_FALSE(line.is_open());
  EXPECT_EQ(line.wait_edge(milliseconds(1)).code(), StatusCode::kFailedPrecondition);
}

TEST(GpioReal, NoChipWithLabel) {
  GpioDataReady line;
  const Expected<void> s = line.open({"accelcal-test-no-such-label", 17});
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable) << s.error().message();
  EXPECT_THAT(s.error().message(),
              HasSubstr("no GPIO chip labelled 'accelcal-test-no-such-label'"));
}

TEST(GpioReal, FileThatIsNotAGpioChip) {
  GpioDataReady line;
  const Expected<void> s = line.open({"/dev/null", 0});
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable);
  // libgpiod 1.6 says ENOTTY, 2.x ENODEV; either way the path is named.
  EXPECT_THAT(s.error().message(), HasSubstr("/dev/null"));
  EXPECT_THAT(s.error().message(),
              ::testing::AnyOf(HasSubstr("not a GPIO chip"), HasSubstr("no GPIO chip")));
}

TEST(GpioReal, ReportsTheLibraryVersion) {
  GpioDataReady line;
  EXPECT_THAT(line.library_version(), HasSubstr("libgpiod "));
  EXPECT_THAT(line.library_version(), HasSubstr(libgpiod_build_version()));
}

}  // namespace
}  // namespace accelcal::linux_drivers
