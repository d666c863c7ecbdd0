#pragma once
// Helpers for the runtime tests: a plugin host on bin/plugins, a small offscreen app.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "deixis/plugin/plugin_host.hpp"
#include "deixis/runtime/app.hpp"
#include "support/plugins.hpp"

namespace dx::runtime::test {


inline std::unique_ptr<PluginHost> test_host() {
  PluginHostOptions options;
  options.extra_paths = {DEIXIS_PLUGIN_DIR};
  options.use_environment = false;
  options.use_default_dir = false;
  options.on_error = [](const std::string&) {};
  auto host = std::make_unique<PluginHost>(options);
  (void)host->load_all();
  return host;
}

// A small offscreen app on the default scenario in virtual time, writing no frames.
inline AppOptions offscreen_options(int frames) {
  AppOptions options;
  options.stage.scenario_path = std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json";
  options.renderer.width = 96;
  options.renderer.height = 72;
  options.renderer.msaa = false;
  options.renderer.shader_dir = DEIXIS_SHADER_DIR;
  options.offscreen = true;
  options.offscreen_dir = "-";
  options.frames = frames;
  options.virtual_time = true;
  options.input_hz = 120.0;
  options.frame_hz = 30.0;
  return options;
}

}  // namespace dx::runtime::test
