#pragma once
// Tests that need a plugin built into bin/plugins skip, saying why, when it is not there
// (a -DDEIXIS_BUILD_PLUGINS=OFF build):
//   TEST(X, Y) { DEIXIS_REQUIRE_PLUGIN("sim_device"); ... }
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace dx::test {

inline bool plugin_built(const std::string& name) {
  return std::filesystem::exists(std::string(DEIXIS_PLUGIN_DIR) + "/" + name + ".so");
}

}  // namespace dx::test

#define DEIXIS_REQUIRE_PLUGIN(name)                                                                 \
  if (!::dx::test::plugin_built(name))                                                              \
  GTEST_SKIP() << name << ".so is not in " DEIXIS_PLUGIN_DIR " (built with DEIXIS_BUILD_PLUGINS=OFF?)"
