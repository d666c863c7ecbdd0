#pragma once
// Writes the trainer as a binary glTF 2.0 (.glb): the joint hierarchy as nodes (rest
// rotations identity, translations only), one skin over every joint, one skinned mesh with a
// primitive per material. Byte-for-byte deterministic: keys in sorted order, numbers rounded
// to fixed decimals, no timestamps.
#include <cstdint>
#include <string>
#include <vector>

#include "deixis/core/error.hpp"

namespace dx::trainer {

struct TrainerStats {
  size_t joints = 0;
  size_t vertices = 0;
  size_t triangles = 0;
  size_t bytes = 0;
};

// The whole .glb file in memory.
std::vector<uint8_t> build_trainer_glb(TrainerStats* stats = nullptr);

// Job: generate and write the trainer to `output_path`.
struct MakeTrainerJob {
  std::string output_path;  // input
  TrainerStats* stats = nullptr;  // optional output

  bool Validate() const { return !output_path.empty(); }
  Status Run() const;
};

}  // namespace dx::trainer
