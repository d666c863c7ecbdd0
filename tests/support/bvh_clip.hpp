#pragma once
// The duration of a BVH clip, from its MOTION header ("Frames:" and "Frame Time:"): tests that
// play an exported clip through the simulated vest time their button presses by it.
#include <filesystem>
#include <fstream>
#include <string>

namespace dx::test {

// (frames - 1) x frame time, in seconds; 0 when the file has no MOTION header.
inline double bvh_duration_s(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string word;
  double frames = 0, frame_time = 0;
  while (in >> word) {
    if (word == "Frames:") in >> frames;
    if (word == "Time:") {
      in >> frame_time;
      break;
    }
  }
  return frames > 1 ? (frames - 1) * frame_time : 0.0;
}

}  // namespace dx::test
