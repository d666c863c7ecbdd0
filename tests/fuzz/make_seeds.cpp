// fuzz_seeds OUT_DIR [TARGET...]: writes the seed corpus of each target (all when none is
// named) into OUT_DIR/<target>/ (tools/fuzz.sh runs it before fuzzing). Exit 2 on bad usage.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_entries.hpp"
#include "seeds.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: fuzz_seeds OUT_DIR [TARGET...]\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path out = argv[1];
  std::vector<std::string> names(argv + 2, argv + argc);
  if (names.empty())
    for (const auto& target : dx::fuzz::targets()) names.push_back(target.name);
  try {
    for (const auto& name : names) {
      if (!dx::fuzz::find_target(name)) {
        std::fprintf(stderr, "fuzz_seeds: no target '%s'\n", name.c_str());
        return 2;
      }
      fs::create_directories(out / name);
      for (const auto& seed : dx::fuzz::make_seeds(name, out / ".scratch" / name))
        std::ofstream(out / name / seed.name, std::ios::binary)
            .write(reinterpret_cast<const char*>(seed.bytes.data()), std::streamsize(seed.bytes.size()));
    }
    fs::remove_all(out / ".scratch");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
