// Replays the committed fuzz corpora (tests/fuzz/corpus/<target>) through a libFuzzer
// harness built as a normal program, so the ordinary ctest build runs every seed through
// the harness's invariants (FUZZ_CHECK aborts, failing the test) without clang or
// libFuzzer. Usage: parallax_fuzz_replay_<target> DIR...; fails when a directory holds no
// input, so a moved or emptied corpus cannot pass.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR...\n", argv[0]);
    return 2;
  }
  namespace fs = std::filesystem;
  for (int i = 1; i < argc; ++i) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(argv[i], ec))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (ec || files.empty()) {
      std::fprintf(stderr, "%s: no inputs in %s\n", argv[0], argv[i]);
      return 1;
    }
    for (const fs::path& p : files) {
      std::ifstream f(p, std::ios::binary);
      const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f),
                                            std::istreambuf_iterator<char>()};
      LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    }
    std::printf("replayed %zu inputs from %s\n", files.size(), argv[i]);
  }
  return 0;
}
