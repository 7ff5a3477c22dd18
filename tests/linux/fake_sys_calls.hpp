// SPDX-License-Identifier: MIT
// A scripted stand-in for the kernel: records every open, close and ioctl,
// copies out each i2c_msg and spi_ioc_transfer exactly as the back end
// built it, and answers reads with chosen bytes or fails with chosen errno.
#pragma once

#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>

#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "accelcal/linux/sys_calls.hpp"

namespace accelcal::linux_drivers::testing {

struct OpenCall {
  std::string path;
  int flags;
};

/// One i2c_msg as the kernel would see it. For a write, `bytes` are the
/// bytes sent; for a read (I2C_M_RD), the bytes the fake returned.
struct I2cMsg {
  std::uint16_t addr;
  std::uint16_t flags;
  std::uint16_t len;
  std::vector<std::uint8_t> bytes;
};

/// One spi_ioc_transfer. `tx` is a copy of the tx buffer (empty when
/// tx_buf was 0); `rx_buf`/`tx_buf` are the raw pointers as passed.
struct SpiXfer {
  std::uint64_t tx_buf;
  std::uint64_t rx_buf;
  std::uint32_t len;
  std::uint32_t speed_hz;
  std::uint16_t delay_usecs;
  std::uint8_t bits_per_word;
  std::uint8_t cs_change;
  std::uint8_t tx_nbits;
  std::uint8_t rx_nbits;
  std::vector<std::uint8_t> tx;
};

class FakeSysCalls final : public SysCalls {
 public:
  // ---- script --------------------------------------------------------------
  /// open() of these paths fails with the given -errno; others succeed.
  std::map<std::string, int> open_errors;
  /// I2C_FUNCS: the mask reported, or an error (-errno) if non-zero.
  unsigned long i2c_funcs = I2C_FUNC_I2C | I2C_FUNC_SMBUS_EMUL;
  int i2c_funcs_error = 0;
  /// Results of successive I2C_RDWR / SPI_IOC_MESSAGE calls: 0 means
  /// "succeed" (the fake then returns what the kernel would: messages or
  /// bytes done), negative is returned as is. Empty: succeed.
  std::deque<int> transfer_results;
  /// Bytes handed out, in order, to I2C_M_RD messages and SPI rx buffers.
  std::deque<std::uint8_t> device_bytes;
  /// SPI device state as spidev keeps it; `spi_mode` starts with SPI_CS_HIGH
  /// as if a device tree had set it, to check that it is preserved.
  std::uint8_t spi_mode = SPI_CS_HIGH;
  std::uint8_t spi_bits = 0;
  std::uint32_t spi_speed = 500000;
  /// The controller clamps speeds to this (0 = no clamp), and ignores mode
  /// writes when `spi_mode_sticks` is false.
  std::uint32_t spi_speed_limit = 0;
  bool spi_mode_sticks = true;
  /// An SPI setup ioctl that fails with the given -errno.
  unsigned long spi_failing_request = 0;
  int spi_failing_error = 0;

  // ---- record --------------------------------------------------------------
  std::vector<OpenCall> opens;
  std::vector<int> closes;
  std::vector<unsigned long> requests;  // every ioctl request, in order
  std::vector<std::vector<I2cMsg>> i2c_transactions;
  std::vector<std::vector<SpiXfer>> spi_messages;

  int open(const char* path, int flags) noexcept override {
    opens.push_back({path, flags});
    const auto it = open_errors.find(path);
    if (it != open_errors.end()) return it->second;
    return next_fd_++;
  }

  int close(int fd) noexcept override {
    closes.push_back(fd);
    return 0;
  }

  int ioctl(int /*fd*/, unsigned long request, void* arg) noexcept override {
    requests.push_back(request);
    if (request == I2C_FUNCS) {
      if (i2c_funcs_error != 0) return i2c_funcs_error;
      *static_cast<unsigned long*>(arg) = i2c_funcs;
      return 0;
    }
    if (request == I2C_RDWR) return i2c_rdwr(*static_cast<i2c_rdwr_ioctl_data*>(arg));
    if (_IOC_TYPE(request) == SPI_IOC_MAGIC && _IOC_NR(request) == 0 &&
        _IOC_DIR(request) == _IOC_WRITE) {
      const std::size_t n = _IOC_SIZE(request) / sizeof(spi_ioc_transfer);
      return spi_message(static_cast<spi_ioc_transfer*>(arg), n);
    }
    if (request == spi_failing_request && spi_failing_error != 0) return spi_failing_error;
    if (request == SPI_IOC_RD_MODE) {
      *static_cast<std::uint8_t*>(arg) = spi_mode;
      return 0;
    }
    if (request == SPI_IOC_WR_MODE) {
      if (spi_mode_sticks) spi_mode = *static_cast<std::uint8_t*>(arg);
      return 0;
    }
    if (request == SPI_IOC_RD_BITS_PER_WORD) {
      *static_cast<std::uint8_t*>(arg) = spi_bits;
      return 0;
    }
    if (request == SPI_IOC_WR_BITS_PER_WORD) {
      spi_bits = *static_cast<std::uint8_t*>(arg);
      return 0;
    }
    if (request == SPI_IOC_RD_MAX_SPEED_HZ) {
      *static_cast<std::uint32_t*>(arg) = spi_speed;
      return 0;
    }
    if (request == SPI_IOC_WR_MAX_SPEED_HZ) {
      const std::uint32_t want = *static_cast<std::uint32_t*>(arg);
      spi_speed = spi_speed_limit != 0 && want > spi_speed_limit ? spi_speed_limit : want;
      return 0;
    }
    return -ENOTTY;
  }

 private:
  int next_result() {
    if (transfer_results.empty()) return 0;
    const int r = transfer_results.front();
    transfer_results.pop_front();
    return r;
  }

  std::uint8_t next_byte() {
    if (device_bytes.empty()) return 0xEE;
    const std::uint8_t b = device_bytes.front();
    device_bytes.pop_front();
    return b;
  }

  int i2c_rdwr(const i2c_rdwr_ioctl_data& data) {
    std::vector<I2cMsg> transaction;
    const int r = next_result();
    for (std::uint32_t i = 0; i < data.nmsgs; ++i) {
      const i2c_msg& m = data.msgs[i];
      I2cMsg rec{m.addr, m.flags, m.len, {}};
      if ((m.flags & I2C_M_RD) != 0) {
        if (r == 0) {
          for (std::uint16_t k = 0; k < m.len; ++k) m.buf[k] = next_byte();
          rec.bytes.assign(m.buf, m.buf + m.len);
        }
      } else {
        rec.bytes.assign(m.buf, m.buf + m.len);
      }
      transaction.push_back(rec);
    }
    i2c_transactions.push_back(transaction);
    return r < 0 ? r : static_cast<int>(data.nmsgs);
  }

  int spi_message(spi_ioc_transfer* xfers, std::size_t n) {
    std::vector<SpiXfer> message;
    const int r = next_result();
    int total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const spi_ioc_transfer& x = xfers[i];
      SpiXfer rec{x.tx_buf,        x.rx_buf,    x.len,      x.speed_hz, x.delay_usecs,
                  x.bits_per_word, x.cs_change, x.tx_nbits, x.rx_nbits, {}};
      if (x.tx_buf != 0) {
        const auto* tx =
            reinterpret_cast<const std::uint8_t*>(static_cast<std::uintptr_t>(x.tx_buf));
        rec.tx.assign(tx, tx + x.len);
      }
      if (x.rx_buf != 0 && r == 0) {
        auto* rx = reinterpret_cast<std::uint8_t*>(static_cast<std::uintptr_t>(x.rx_buf));
        for (std::uint32_t k = 0; k < x.len; ++k) rx[k] = next_byte();
      }
      total += static_cast<int>(x.len);
      message.push_back(rec);
    }
    spi_messages.push_back(message);
    return r < 0 ? r : total;
  }

  int next_fd_ = 3;
};

}  // namespace accelcal::linux_drivers::testing
