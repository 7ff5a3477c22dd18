// SPDX-License-Identifier: MIT
// Reset handler and vector table for a Cortex-M4F: copy .data, zero .bss,
// enable the FPU (CP10/CP11 full access), paint the stack, run the static
// constructors, call app_main(), exit with its code. No newlib crt0.
#include <cstdint>

#include "board.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
}

namespace {
constexpr std::uint32_t kStackPaint = 0xA5A5A5A5U;
volatile std::uint32_t* const kCpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U);
}  // namespace

extern "C" [[noreturn]] void Reset_Handler() {
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* p = &_sbss; p < &_ebss;) *p++ = 0;
  *kCpacr = *kCpacr | (0xFU << 20);
  __asm volatile("dsb\n isb" ::: "memory");
  // Paint the stack below the current frame (high-water mark: stack_used()).
  std::uint32_t* sp = nullptr;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_sstack; p < sp - 16;) *p++ = kStackPaint;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  board::exit(app_main());
}

extern "C" [[noreturn]] void Fault_Handler() {
  board::console_write("FAULT: processor exception\n");
  board::exit(3);
}

std::size_t board::stack_used() noexcept {
  const std::uint32_t* p = &_sstack;
  while (p < &_estack && *p == kStackPaint) ++p;
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(&_estack) -
                                  reinterpret_cast<std::uintptr_t>(p));
}

// Initial SP, reset, then NMI ... SysTick (all faults go to one handler).
__attribute__((section(".isr_vector"), used)) void* const kVectors[16] = {
    &_estack,
    reinterpret_cast<void*>(&Reset_Handler),
    reinterpret_cast<void*>(&Fault_Handler),  // NMI
    reinterpret_cast<void*>(&Fault_Handler),  // HardFault
    reinterpret_cast<void*>(&Fault_Handler),  // MemManage
    reinterpret_cast<void*>(&Fault_Handler),  // BusFault
    reinterpret_cast<void*>(&Fault_Handler),  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    reinterpret_cast<void*>(&Fault_Handler),  // SVCall
    reinterpret_cast<void*>(&Fault_Handler),  // DebugMonitor
    nullptr,
    reinterpret_cast<void*>(&Fault_Handler),  // PendSV
    reinterpret_cast<void*>(&Fault_Handler),  // SysTick
};

// The C and C++ runtime hooks an image must not take from the libraries:
// newlib's abort() raises a signal (whose table is malloc'd), libsupc++'s
// __cxa_pure_virtual calls std::terminate (exception machinery).
extern "C" [[noreturn]] void abort() {
  board::console_write("FAULT: abort\n");
  board::exit(134);
}
extern "C" [[noreturn]] void __cxa_pure_virtual() {
  board::console_write("FAULT: pure virtual call\n");
  board::exit(134);
}
