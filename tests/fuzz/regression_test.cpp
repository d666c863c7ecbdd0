// Replays through the fuzz entry points (fuzz_entries.hpp) what the fuzzers need and found:
//  - every seed of every target is accepted (the corpus stays made of valid inputs, and the
//    entries really reach the parsers);
//  - every input in tests/fuzz/regressions/<target>/ (one that crashed, hung or ran out of
//    memory once) now gives a clean outcome: accepted, or refused with a one-line message.
// Built in every build (no libFuzzer needed); under -DDEIXIS_SANITIZE=ON the sanitizers check it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "fuzz_entries.hpp"
#include "seeds.hpp"

namespace dx::fuzz {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return fs::path(DEIXIS_TEST_BINARY_DIR) / "fuzz_scratch" / name; }

TEST(FuzzSeeds, EverySeedIsAccepted) {
  for (const auto& target : targets()) {
    const auto seeds = make_seeds(target.name, scratch(target.name));
    EXPECT_FALSE(seeds.empty()) << target.name;
    for (const auto& seed : seeds) {
      const Outcome outcome = target.entry(seed.bytes);
      EXPECT_TRUE(outcome.accepted) << target.name << "/" << seed.name << ": " << outcome.error;
    }
  }
}

TEST(FuzzSeeds, GarbageIsRefusedWithAMessage) {
  // Not one target takes a few random-looking bytes: the entries do report refusals.
  const std::vector<uint8_t> garbage = {0x13, 0x37, 0xFE, 0x00, 0x42, 0x99, 0x01, 0x7F};
  for (const auto& target : targets()) {
    const Outcome outcome = target.entry(garbage);
    EXPECT_FALSE(outcome.accepted) << target.name;
    EXPECT_FALSE(outcome.error.empty()) << target.name;
  }
}

TEST(FuzzRegressions, EverySavedInputGivesACleanOutcome) {
  const fs::path folder = fs::path(DEIXIS_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  size_t replayed = 0;
  for (const auto& target_dir : fs::directory_iterator(folder)) {
    if (!target_dir.is_directory()) continue;
    const Target* target = find_target(target_dir.path().filename().string());
    if (!target) {
      std::printf("skipping %s: no such fuzz target in this build\n", target_dir.path().c_str());
      continue;
    }
    for (const auto& file : fs::directory_iterator(target_dir.path())) {
      const Outcome outcome = target->entry(read_bytes(file.path()));
      ++replayed;
      if (outcome.accepted) continue;
      EXPECT_FALSE(outcome.error.empty()) << file.path();
      EXPECT_EQ(outcome.error.find('\n'), std::string::npos) << file.path() << ": " << outcome.error;
    }
  }
  std::printf("replayed %zu saved fuzz inputs\n", replayed);
}

}  // namespace
}  // namespace dx::fuzz
