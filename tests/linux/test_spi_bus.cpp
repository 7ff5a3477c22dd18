// SPDX-License-Identifier: MIT
// LinuxSpiBus against a fake kernel: the open-time mode / word size / speed
// ioctls and their read-backs, and the exact spi_ioc_transfer pairs of a
// register read and write (include/uapi/linux/spi/spidev.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>

#include <cerrno>
#include <chrono>
#include <cstdint>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/linux/spi_bus.hpp"
#include "fake_sys_calls.hpp"
#include "opened.hpp"

namespace accelcal::linux_drivers {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using ::testing::ElementsAre;
using testing::FakeSysCalls;
using ::testing::HasSubstr;
using testing::Opened;

constexpr microseconds kTimeout = milliseconds(100);

std::uint64_t ptr(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p);
}

class SpiBusTest : public ::testing::Test {
 protected:
  FakeSysCalls sys;
  VirtualClock clock;
  LinuxSpiBus bus{sys, clock};
};

TEST_F(SpiBusTest, OpenSetsModeBitsAndSpeedAndReadsThemBack) {
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", SPI_MODE_3, 1000000)));
  ASSERT_EQ(sys.opens.size(), 1u);
  EXPECT_EQ(sys.opens[0].path, "/dev/spidev0.0");
  EXPECT_EQ(sys.opens[0].flags, O_RDWR | O_CLOEXEC);
  EXPECT_THAT(sys.requests, ElementsAre(SPI_IOC_RD_MODE, SPI_IOC_WR_MODE, SPI_IOC_RD_MODE,
                                        SPI_IOC_WR_BITS_PER_WORD, SPI_IOC_RD_BITS_PER_WORD,
                                        SPI_IOC_WR_MAX_SPEED_HZ, SPI_IOC_RD_MAX_SPEED_HZ));
  // CPOL|CPHA set; SPI_CS_HIGH from the device tree kept.
  EXPECT_EQ(sys.spi_mode, SPI_MODE_3 | SPI_CS_HIGH);
  EXPECT_EQ(sys.spi_bits, 8);
  EXPECT_EQ(sys.spi_speed, 1000000u);
  EXPECT_EQ(bus.mode(), SPI_MODE_3 | SPI_CS_HIGH);
  EXPECT_EQ(bus.speed_hz(), 1000000u);
  EXPECT_EQ(bus.kind(), BusKind::kSpi);
  EXPECT_EQ(bus.describe(), "spi /dev/spidev0.0 mode 3 1000000 Hz");
}

TEST_F(SpiBusTest, ModeZeroClearsClockBits) {
  sys.spi_mode = SPI_MODE_3;
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.1", SPI_MODE_0, 2000000)));
  EXPECT_EQ(sys.spi_mode, SPI_MODE_0);
}

TEST_F(SpiBusTest, ReadIsCommandByteThenRxTransferInOneMessage) {
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", SPI_MODE_3, 1000000)));
  sys.device_bytes = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  std::uint8_t out[6] = {};
  // ADXL345: read bit 0x80 | multi-byte bit 0x40 | DATAX0 0x32, set by the driver.
  ASSERT_TRUE(bus.read_registers(0x80 | 0x40 | 0x32, out, sizeof out, kTimeout).ok())
      << bus.last_error();
  EXPECT_THAT(out, ElementsAre(0x11, 0x22, 0x33, 0x44, 0x55, 0x66));

  ASSERT_EQ(sys.spi_messages.size(), 1u);
  const auto& m = sys.spi_messages[0];
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].len, 1u);
  EXPECT_THAT(m[0].tx, ElementsAre(0xF2));
  EXPECT_EQ(m[0].rx_buf, 0u);
  EXPECT_EQ(m[1].len, 6u);
  EXPECT_EQ(m[1].tx_buf, 0u);        // zeros clocked out
  EXPECT_EQ(m[1].rx_buf, ptr(out));  // straight into the caller's buffer
  for (const auto& x : m) {
    EXPECT_EQ(x.speed_hz, 1000000u);
    EXPECT_EQ(x.bits_per_word, 8);
    EXPECT_EQ(x.cs_change, 0);  // CS stays asserted across the message
    EXPECT_EQ(x.delay_usecs, 0);
    EXPECT_EQ(x.tx_nbits, 0);
    EXPECT_EQ(x.rx_nbits, 0);
  }
}

TEST_F(SpiBusTest, WriteIsCommandByteThenTxTransfer) {
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", SPI_MODE_3, 5000000)));
  const std::uint8_t data[2] = {0x08, 0x0B};
  ASSERT_TRUE(bus.write_registers(0x40 | 0x2D, data, 2, kTimeout).ok());
  ASSERT_TRUE(bus.write_registers(0x31, nullptr, 0, kTimeout).ok());

  ASSERT_EQ(sys.spi_messages.size(), 2u);
  const auto& m = sys.spi_messages[0];
  ASSERT_EQ(m.size(), 2u);
  EXPECT_THAT(m[0].tx, ElementsAre(0x6D));
  EXPECT_EQ(m[1].len, 2u);
  EXPECT_EQ(m[1].tx_buf, ptr(data));
  EXPECT_THAT(m[1].tx, ElementsAre(0x08, 0x0B));
  EXPECT_EQ(m[1].rx_buf, 0u);
  EXPECT_EQ(m[1].speed_hz, 5000000u);
  // A bare command byte is one transfer.
  ASSERT_EQ(sys.spi_messages[1].size(), 1u);
  EXPECT_THAT(sys.spi_messages[1][0].tx, ElementsAre(0x31));
}

TEST_F(SpiBusTest, MissingDeviceSaysEnableSpi) {
  sys.open_errors["/dev/spidev0.0"] = -ENOENT;
  const Expected<void> opened = bus.open("/dev/spidev0.0", 3, 1000000);
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(opened.error().message(), HasSubstr("/dev/spidev0.0: no such device"));
  EXPECT_THAT(opened.error().message(), HasSubstr("dtparam=spi=on"));
}

TEST_F(SpiBusTest, PermissionDeniedNamesTheSpiGroup) {
  sys.open_errors["/dev/spidev0.0"] = -EACCES;
  const Expected<void> opened = bus.open("/dev/spidev0.0", 3, 1000000);
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(opened.error().message(), HasSubstr("'spi' group"));
}

TEST_F(SpiBusTest, BadModeOrSpeedRefusedBeforeOpening) {
  EXPECT_EQ(bus.open("/dev/spidev0.0", 4, 1000000).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.open("/dev/spidev0.0", 3, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(sys.opens.empty());
}

TEST_F(SpiBusTest, ModeThatDoesNotStickIsUnsupported) {
  sys.spi_mode_sticks = false;
  const Expected<void> opened = bus.open("/dev/spidev0.0", 3, 1000000);
  EXPECT_EQ(opened.status().code(), StatusCode::kUnsupported);
  EXPECT_THAT(opened.error().message(), HasSubstr("device reports 0"));
  EXPECT_FALSE(bus.is_open());
  EXPECT_THAT(sys.closes, ElementsAre(3));
}

TEST_F(SpiBusTest, SpeedReadBackIsUsedWhenLower) {
  sys.spi_speed_limit = 800000;  // a controller that stores a lower maximum
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", 3, 1000000)));
  EXPECT_EQ(bus.speed_hz(), 800000u);
  std::uint8_t out[1];
  ASSERT_TRUE(bus.read_registers(0x80, out, 1, kTimeout).ok());
  EXPECT_EQ(sys.spi_messages[0][1].speed_hz, 800000u);
}

TEST_F(SpiBusTest, SetupIoctlFailureClosesTheDevice) {
  sys.spi_failing_request = SPI_IOC_WR_MAX_SPEED_HZ;
  sys.spi_failing_error = -EINVAL;
  const Expected<void> opened = bus.open("/dev/spidev0.0", 3, 1000000);
  EXPECT_EQ(opened.status().code(), StatusCode::kUnsupported);
  EXPECT_THAT(opened.error().message(), HasSubstr("SPI_IOC_WR_MAX_SPEED_HZ"));
  EXPECT_THAT(sys.closes, ElementsAre(3));
}

TEST_F(SpiBusTest, NotAnSpidevDevice) {
  sys.spi_failing_request = SPI_IOC_RD_MODE;
  // ENOTTY: a tty; ENOSYS: the same file under qemu-user.
  for (int err : {ENOTTY, EINVAL, ENOSYS}) {
    sys.spi_failing_error = -err;
    const Expected<void> opened = bus.open("/dev/ttyS0", 3, 1000000);
    EXPECT_EQ(opened.status().code(), StatusCode::kUnsupported) << err;
    EXPECT_THAT(opened.error().message(), HasSubstr("spidev"));
  }
}

TEST_F(SpiBusTest, TransferErrorsMapToDocumentedCodes) {
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", 3, 1000000)));
  std::uint8_t out[4];
  const struct {
    int err;
    StatusCode code;
    const char* words;
  } cases[] = {
      {EMSGSIZE, StatusCode::kInvalidArgument, "spidev.bufsiz"},
      {ETIMEDOUT, StatusCode::kDeadlineExceeded, "timed out"},
      {ESHUTDOWN, StatusCode::kUnavailable, "went away"},
      {EINVAL, StatusCode::kInvalidArgument, "refused"},
      {EIO, StatusCode::kUnavailable, "EIO"},
  };
  for (const auto& c : cases) {
    sys.transfer_results = {-c.err};
    EXPECT_EQ(bus.read_registers(0x80, out, sizeof out, kTimeout).code(), c.code) << c.err;
    EXPECT_THAT(bus.last_error(), HasSubstr(c.words)) << c.err;
    EXPECT_THAT(bus.last_error(), HasSubstr("/dev/spidev0.0")) << c.err;
  }
}

TEST_F(SpiBusTest, EagainRetryIsBounded) {
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", 3, 1000000)));
  sys.transfer_results = {-EAGAIN, -EAGAIN, -EAGAIN, 0};
  std::uint8_t out[1];
  EXPECT_EQ(bus.read_registers(0x80, out, 1, kTimeout).code(), StatusCode::kUnavailable);
  EXPECT_EQ(sys.spi_messages.size(), 3u);
}

TEST_F(SpiBusTest, BadArgumentsNeverReachTheKernel) {
  ASSERT_TRUE(Opened(bus.open("/dev/spidev0.0", 3, 1000000)));
  std::uint8_t out[1];
  EXPECT_EQ(bus.read_registers(0x80, nullptr, 1, kTimeout).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.read_registers(0x80, out, 0, kTimeout).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.write_registers(0x00, nullptr, 1, kTimeout).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(sys.spi_messages.empty());
}

TEST(SpiBusReal, NoDeviceOnThisMachine) {
  LinuxSpiBus bus;
  const Expected<void> opened = bus.open("/dev/spidev-accelcal-test-none", 3, 1000000);
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(opened.error().message(), HasSubstr("ENOENT"));
}

TEST(SpiBusReal, NonSpidevFileIsRefused) {
  LinuxSpiBus bus;
  const Expected<void> opened = bus.open("/dev/null", 3, 1000000);
  EXPECT_EQ(opened.status().code(), StatusCode::kUnsupported) << opened.error().message();
}

}  // namespace
}  // namespace accelcal::linux_drivers
