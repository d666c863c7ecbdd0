// One libFuzzer target: fuzz_<name> calls the entry point DEIXIS_FUZZ_TARGET (fuzz_entries.hpp).
// A crash, a sanitizer report, an abort, more than -timeout seconds or -rss_limit_mb per input
// is a finding; a parser's error is not.
#include <cstdio>
#include <cstdlib>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const dx::fuzz::Target* target = [] {
    const auto* found = dx::fuzz::find_target(DEIXIS_FUZZ_TARGET);
    if (!found) {
      std::fprintf(stderr, "fuzz target %s is not in this build\n", DEIXIS_FUZZ_TARGET);
      std::exit(2);
    }
    return found;
  }();
  (void)target->entry({data, size});
  return 0;
}
