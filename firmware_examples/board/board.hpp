// SPDX-License-Identifier: MIT
// The board interface the firmware examples are written against: what a
// real board (an STM32, an nRF52, ...) implements with its HAL, and what
// emulated_board.cpp implements for QEMU's mps2-an386 with semihosting and a
// register file that replays recorded ADXL345 samples.
#pragma once

#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"

/// The application's entry point, called by the reset handler after the C++
/// runtime is set up (C++ forbids calling main); its value is the exit code.
int app_main();

namespace board {

/// Clocks, pins, console. Call first.
void init() noexcept;

/// The ADXL345 on the board's I2C bus (7-bit address 0x53): a RegisterBus
/// (accelcal/drivers/register_bus.hpp: send `first`, then read or write n
/// bytes in one transaction).
accelcal::RegisterBus& accel_bus() noexcept;
/// The board's time (the driver sleeps on it in self-test and FIFO reads).
accelcal::Clock& clock() noexcept;
/// True once no more samples will come (the emulated board's recording has
/// played out; a real board never says so).
bool input_exhausted() noexcept;

/// The flash page that holds the calibration blob, and its size.
const std::uint8_t* calibration_page() noexcept;
std::size_t calibration_page_size() noexcept;

/// Writes a NUL-terminated string to the console (semihosting, a UART, RTT).
void console_write(const char* text) noexcept;
/// Ends the program (semihosting exit; a real board resets or sleeps).
[[noreturn]] void exit(int code) noexcept;

/// A free-running 24-bit down-counter (SysTick on the processor clock).
std::uint32_t timer_now() noexcept;
/// Ticks from `earlier` to `later` (less than 2^24 apart).
inline std::uint32_t timer_elapsed(std::uint32_t earlier, std::uint32_t later) noexcept {
  return (earlier - later) & 0xFFFFFFU;
}
/// Runs exactly 2·n + 1 instructions (a subs/bne loop), to convert timer
/// ticks into instructions under QEMU's -icount.
void run_instructions(std::uint32_t n) noexcept;

/// Bytes of the stack used so far (high-water mark of a painted stack).
std::size_t stack_used() noexcept;

}  // namespace board
