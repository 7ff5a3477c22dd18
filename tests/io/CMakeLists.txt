# SPDX-License-Identifier: MIT
accelcal_add_test(test_io_csv_reader SOURCES test_csv_reader.cpp LIBS accelcal::io)
accelcal_add_test(test_io_input_layouts SOURCES test_input_layouts.cpp LIBS accelcal::io)
accelcal_add_test(test_io_csv_writer SOURCES test_csv_writer.cpp LIBS accelcal::io)
accelcal_add_test(test_io_calibration_json SOURCES test_calibration_json.cpp LIBS accelcal::io)

if(ACCELCAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_csv bench_csv.cpp)
  target_link_libraries(bench_csv PRIVATE accelcal::io benchmark::benchmark)
  accelcal_host_warnings(bench_csv)
endif()
