// SPDX-License-Identifier: MIT
// ns per sample of the core's per-sample paths: angle inversion (1, 2, 3
// axes) and 3-axis correction, in float and double. Each iteration handles
// a block of kBlock pre-generated samples so loop and timer overheads
// amortise; the "per_sample" counter (CPU time per sample) is the figure
// docs/performance.md quotes.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <random>

#include "accelcal/axis1.hpp"
#include "accelcal/axis2.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/orientation.hpp"

namespace {

using namespace accelcal;

constexpr std::size_t kBlock = 1024;

void per_sample(benchmark::State& state) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kBlock));
  state.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(kBlock),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <typename T>
void Axis1Inversion(benchmark::State& state) {
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> angle(0.0, 3.14159);
  const Axis1Params<T> p{T(1.00607), T(-0.07524)};
  std::array<T, kBlock> x{};
  for (auto& v : x) v = axis1_reading(p, static_cast<T>(angle(gen)));
  for (auto _ : state) {
    for (const T v : x) {
      const auto r = invert_axis1(p, v);
      benchmark::DoNotOptimize(r);
    }
  }
  per_sample(state);
}

template <typename T>
void Axis2Inversion(benchmark::State& state) {
  std::mt19937 gen(2);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  const Axis2Params<T> p{T(0.998446), T(-0.130315), T(-0.05326),
                         T(1.005995), T(-0.066487), T(0.13322)};
  std::array<Axis2Reading<T>, kBlock> x{};
  for (auto& v : x) v = axis2_reading(p, static_cast<T>(angle(gen)));
  const auto inv = Axis2Inverse<T>::create(p);
  for (auto _ : state) {
    for (const auto& v : x) {
      const auto r = inv->invert(v.x, v.z);
      benchmark::DoNotOptimize(r);
    }
  }
  per_sample(state);
}

template <typename T>
std::array<Vector3<T>, kBlock> readings3(const Axis3Params<T>& p) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> c(-1.0, 1.0), phi(-3.14159, 3.14159);
  std::array<Vector3<T>, kBlock> x;
  for (auto& v : x) {
    v = axis3_reading(
        p, gravity_from_spherical(static_cast<T>(std::acos(c(gen))), static_cast<T>(phi(gen))));
  }
  return x;
}

template <typename T>
Axis3Params<T> sensor3() {
  Axis3Params<T> p;
  p.M << T(1.02), T(0.01), T(-0.02), T(0.015), T(0.97), T(0.01), T(0), T(-0.01), T(1.01);
  p.b << T(0.05), T(-0.03), T(0.1);
  return p;
}

template <typename T>
void Axis3Correction(benchmark::State& state) {
  const auto p = sensor3<T>();
  const auto x = readings3(p);
  const auto c = make_axis3_correction(p);
  for (auto _ : state) {
    for (const auto& v : x) {
      const auto g = correct_axis3(*c, v);
      benchmark::DoNotOptimize(g);
    }
  }
  per_sample(state);
}

// The 3-axis angles alone, from calibrated readings.
template <typename T>
void Axis3Spherical(benchmark::State& state) {
  const auto x = readings3(Axis3Params<T>{Matrix3<T>::Identity(), Vector3<T>::Zero()});
  for (auto _ : state) {
    for (const auto& g : x) {
      const auto s = spherical_from_gravity(g);
      benchmark::DoNotOptimize(s);
    }
  }
  per_sample(state);
}

template <typename T>
void Axis3RollPitch(benchmark::State& state) {
  const auto x = readings3(Axis3Params<T>{Matrix3<T>::Identity(), Vector3<T>::Zero()});
  for (auto _ : state) {
    for (const auto& g : x) {
      const auto rp = roll_pitch_from_gravity(g);
      benchmark::DoNotOptimize(rp);
    }
  }
  per_sample(state);
}

// Correction followed by both angle sets of the contract's `apply` output.
template <typename T>
void Axis3CorrectionAndAngles(benchmark::State& state) {
  const auto p = sensor3<T>();
  const auto x = readings3(p);
  const auto c = make_axis3_correction(p);
  for (auto _ : state) {
    for (const auto& v : x) {
      const auto g = correct_axis3(*c, v);
      const auto s = spherical_from_gravity(*g);
      const auto rp = roll_pitch_from_gravity(*g);
      benchmark::DoNotOptimize(s);
      benchmark::DoNotOptimize(rp);
    }
  }
  per_sample(state);
}

BENCHMARK_TEMPLATE(Axis1Inversion, float);
BENCHMARK_TEMPLATE(Axis1Inversion, double);
BENCHMARK_TEMPLATE(Axis2Inversion, float);
BENCHMARK_TEMPLATE(Axis2Inversion, double);
BENCHMARK_TEMPLATE(Axis3Correction, float);
BENCHMARK_TEMPLATE(Axis3Correction, double);
BENCHMARK_TEMPLATE(Axis3Spherical, float);
BENCHMARK_TEMPLATE(Axis3Spherical, double);
BENCHMARK_TEMPLATE(Axis3RollPitch, float);
BENCHMARK_TEMPLATE(Axis3RollPitch, double);
BENCHMARK_TEMPLATE(Axis3CorrectionAndAngles, float);
BENCHMARK_TEMPLATE(Axis3CorrectionAndAngles, double);

}  // namespace
