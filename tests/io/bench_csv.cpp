// SPDX-License-Identifier: MIT
// Throughput of the recording CSV reader and writer on a 3-axis recording
// (1 M rows by default; --rows N via the benchmark argument below).
// Run: build/<dir>/tests/io/bench_csv [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"

namespace {

using namespace accelcal::io;
using accelcal::Expected;

constexpr std::size_t kRows = 1000000;

// A recording like a simulated 1 kHz one: full-precision noisy readings.
Recording make_recording(std::size_t rows) {
  Recording rec;
  rec.layout = RecordingLayout::make(3);
  rec.reserve(rows);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.004);
  for (std::size_t i = 0; i < rows; ++i) {
    Sample s;
    s.t = static_cast<double>(i) * 1e-3;
    s.ax = 0.0123 + noise(rng);
    s.ay = -0.0456 + noise(rng);
    s.az = 0.9987 + noise(rng);
    rec.push_back(s);
  }
  return rec;
}

const std::string& bench_file() {
  static const std::string path = [] {
    const std::string p = (std::filesystem::temp_directory_path() /
                           ("accelcal-bench-csv-" + std::to_string(::getpid()) + ".csv"))
                              .string();
    if (!write_recording(p, make_recording(kRows)).ok()) std::abort();
    return p;
  }();
  return path;
}

void BM_ReadWholeFile(benchmark::State& state) {
  const std::string& path = bench_file();
  const auto bytes = std::filesystem::file_size(path);
  for (auto _ : state) {
    Expected<Recording> r = read_recording(path);
    if (!r.ok() || r->size() != kRows) state.SkipWithError("wrong row count");
    if (r.ok()) benchmark::DoNotOptimize(r->az.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kRows));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_ReadWholeFile)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadStreaming(benchmark::State& state) {
  const std::string& path = bench_file();
  const auto bytes = std::filesystem::file_size(path);
  for (auto _ : state) {
    Expected<RecordingReader> reader = RecordingReader::open(path);
    if (!reader.ok()) {
      state.SkipWithError("cannot open");
      break;
    }
    Sample s;
    double sum = 0.0;
    std::size_t n = 0;
    for (;;) {
      const Expected<bool> more = reader->next(s);
      if (!more.ok() || !*more) break;
      sum += s.az;
      ++n;
    }
    benchmark::DoNotOptimize(sum);
    if (n != kRows) state.SkipWithError("wrong row count");
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kRows));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_ReadStreaming)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Write(benchmark::State& state) {
  static const Recording rec = make_recording(kRows);
  const std::string out = bench_file() + ".out";
  for (auto _ : state) {
    // Includes fsync and rename, as the tool does.
    if (!write_recording(out, rec).ok()) state.SkipWithError("write failed");
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kRows));
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(std::filesystem::file_size(out)));
  std::filesystem::remove(out);
}
BENCHMARK(BM_Write)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove(bench_file());
  return 0;
}
