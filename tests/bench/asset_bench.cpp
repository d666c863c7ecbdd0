// Asset loading: RobotExpressive.glb (target <= 30 ms), trainer.glb, and parsing a 2 MB BVH
// (target <= 50 ms). Files that are absent are reported as skipped.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace {

namespace fs = std::filesystem;

void load_glb(benchmark::State& state, const std::string& path) {
  if (!fs::exists(path)) {
    state.SkipWithError(("skipped: absent " + path).c_str());
    return;
  }
  for (auto _ : state) {
    auto model = dx::load_gltf(path);
    if (!model) {
      state.SkipWithError(model.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(model->skeleton.size());
  }
}

void BM_LoadRobotExpressive(benchmark::State& state) {
  load_glb(state, std::string(DEIXIS_SHARED_DATA_DIR) + "/characters/RobotExpressive.glb");
}
BENCHMARK(BM_LoadRobotExpressive)->Unit(benchmark::kMillisecond);

void BM_LoadTrainer(benchmark::State& state) {
  load_glb(state, std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb");
}
BENCHMARK(BM_LoadTrainer)->Unit(benchmark::kMillisecond);

// About 2 MB of BVH text: the hierarchy of a real capture (Bandai, or a synthetic 22-joint one
// when the data is absent) with its frames repeated.
std::string two_megabyte_bvh() {
  std::string text;
  const fs::path real = fs::path(DEIXIS_SHARED_DATA_DIR) / "bvh/bandai/dataset-2_wave-right-hand_normal_001.bvh";
  if (fs::exists(real)) {
    std::ifstream in(real, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  } else {
    text = "HIERARCHY\nROOT j0\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    for (int j = 1; j < 22; ++j)
      text += " JOINT j" + std::to_string(j) + "\n {\n OFFSET 1.5 2.25 -0.75\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    text += " End Site\n {\n OFFSET 0 1 0\n }\n";
    for (int j = 0; j < 22; ++j) text += "}\n";
    text += "MOTION\nFrames: 1\nFrame Time: 0.0333333\n";
    for (int c = 0; c < 132; ++c) text += std::to_string(c * 0.731 - 40.0) + " ";
    text += "\n";
  }
  const size_t motion = text.find("MOTION");
  const size_t first_frame = text.find('\n', text.find("Frame Time:", motion)) + 1;
  const std::string header = text.substr(0, motion);
  const std::string frames = text.substr(first_frame);
  const size_t frame_lines = std::count(frames.begin(), frames.end(), '\n');
  std::string body;
  size_t count = 0;
  while (body.size() < (2u << 20)) {
    body += frames;
    count += frame_lines;
  }
  return header + "MOTION\nFrames: " + std::to_string(count) + "\nFrame Time: 0.0333333\n" + body;
}

void BM_ParseBvh2MB(benchmark::State& state) {
  const std::string text = two_megabyte_bvh();
  for (auto _ : state) {
    auto data = dx::parse_bvh(text, "bench.bvh");
    if (!data) {
      state.SkipWithError(data.error().message.c_str());
      return;
    }
    benchmark::DoNotOptimize(data->motion.rotations.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(text.size()));
  state.counters["MB"] = double(text.size()) / (1 << 20);
}
BENCHMARK(BM_ParseBvh2MB)->Unit(benchmark::kMillisecond);

}  // namespace
