// A plain main for a libFuzzer entry point (cmake/NytrFuzz.cmake): runs LLVMFuzzerTestOneInput
// over every file of the seed folders given on the command line. Without libFuzzer, this checks on
// every ctest run that each committed seed is still handled; a crash, a sanitizer report or an
// escaping exception fails the run. An empty or missing folder fails too: a target without seeds
// is a mistake.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  size_t count = 0;
  for (int a = 1; a < argc; ++a) {
    std::error_code ec;
    if (!fs::is_directory(argv[a], ec)) {
      std::fprintf(stderr, "%s: not a folder\n", argv[a]);
      return 1;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(argv[a]))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      std::ifstream in(f, std::ios::binary);
      std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
      ++count;
    }
  }
  if (count == 0) {
    std::fprintf(stderr, "no seed files\n");
    return 1;
  }
  std::printf("%zu seeds handled\n", count);
  return 0;
}
