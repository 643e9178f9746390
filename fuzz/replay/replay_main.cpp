// A standalone main() for the fuzz targets of fuzz/ (docs/testing.md, "Sanitizers"): it feeds
// each given file, and every regular file of each given folder (sorted by name), once to the
// target's LLVMFuzzerTestOneInput, the way libFuzzer's `-runs=0 <corpus>` does, but without
// libFuzzer, so that any compiler (g++ in CI) can build it, under ASan + UBSan:
//
//   fuzz_replay_<target> <file or folder>...
//
// Each input is passed in a heap buffer of exactly its size, as libFuzzer does, so that
// AddressSanitizer sees a read past its end. The empty input is run first. A target reports a
// broken contract by aborting (fuzz/fuzz_support.h), the sanitizers report by aborting too, so
// exit 0 means every input kept the contract. Exit 2: a usage error, an unreadable path, or no
// input at all (a replay of nothing must not pass).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

bool read_file(const fs::path& path, std::vector<std::uint8_t>& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

void run_one(const std::vector<std::uint8_t>& bytes) {
  // Exactly `size` bytes on the heap (an empty input is a 0-byte allocation, as in libFuzzer).
  std::vector<std::uint8_t> copy(bytes);
  copy.shrink_to_fit();
  (void)LLVMFuzzerTestOneInput(copy.data(), copy.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: %s <file or folder>...\n", argv[0]);
    return argc < 2 ? 2 : 0;
  }
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg = argv[i];
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> files;
      for (const fs::directory_entry& entry : fs::directory_iterator(arg, ec)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
      if (ec) {
        std::fprintf(stderr, "replay: cannot list %s: %s\n", arg.c_str(), ec.message().c_str());
        return 2;
      }
      std::sort(files.begin(), files.end());
      inputs.insert(inputs.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(arg, ec)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "replay: %s is neither a file nor a folder\n", arg.c_str());
      return 2;
    }
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "replay: no input files in the given folders\n");
    return 2;
  }
  run_one({});
  std::vector<std::uint8_t> bytes;
  for (const fs::path& path : inputs) {
    if (!read_file(path, bytes)) {
      std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
      return 2;
    }
    std::printf("replay: %s (%zu bytes)\n", path.c_str(), bytes.size());
    std::fflush(stdout);
    run_one(bytes);
  }
  std::printf("replay: %zu inputs and the empty input kept the contract\n", inputs.size());
  return 0;
}
