// SPDX-License-Identifier: MIT
// Replays fuzz inputs through a harness without libFuzzer: each argument is
// a file or a folder (walked recursively, in sorted order so runs repeat).
// Used by the fuzz_replay.* tests, so every corpus file, crashes included,
// runs in every build; a harness that traps or throws fails the test.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      for (const auto& entry : fs::recursive_directory_iterator(arg)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
    } else if (fs::is_regular_file(arg, ec)) {
      files.push_back(arg);
    } else {
      std::cerr << "replay: " << arg.string() << ": no such file or folder\n";
      return 2;
    }
  }
  // An empty corpus would pass without testing anything.
  if (files.empty()) {
    std::cerr << "replay: no inputs (usage: replay FILE_OR_FOLDER...)\n";
    return 2;
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::cerr << "replay: " << f.string() << ": cannot read\n";
      return 2;
    }
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    // Printed first, so the input that crashes is the last name shown.
    std::cout << f.string() << " (" << bytes.size() << " bytes)" << std::endl;
    // A copy of exactly its size, so ASan sees any read past the end; never
    // a null pointer, as with libFuzzer.
    std::vector<std::uint8_t> data(bytes.begin(), bytes.end());
    static std::uint8_t none = 0;
    LLVMFuzzerTestOneInput(data.empty() ? &none : data.data(), data.size());
  }
  std::cout << "replayed " << files.size() << " inputs" << std::endl;
  return 0;
}
