// make_trainer: writes the default trainer character (content/characters/trainer.glb).
//   make_trainer [--out PATH]   default PATH: content/characters/trainer.glb
#include <cstdio>
#include <string>

#include "trainer_glb.hpp"

int main(int argc, char** argv) {
  dx::trainer::MakeTrainerJob job{"content/characters/trainer.glb"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf("usage: make_trainer [--out PATH]\n  writes the default trainer (.glb); default PATH %s\n",
                  job.output_path.c_str());
      return 0;
    }
    if (arg == "--out" && i + 1 < argc) {
      job.output_path = argv[++i];
    } else {
      std::fprintf(stderr, "make_trainer: unknown argument '%s' (try --help)\n", arg.c_str());
      return 2;
    }
  }
  dx::trainer::TrainerStats stats;
  job.stats = &stats;
  if (dx::Status status = job.Run(); !status) {
    std::fprintf(stderr, "make_trainer: %s\n", status.message().c_str());
    return 1;
  }
  std::printf("make_trainer: wrote %s (%zu joints, %zu vertices, %zu triangles, %zu bytes)\n",
              job.output_path.c_str(), stats.joints, stats.vertices, stats.triangles, stats.bytes);
  return 0;
}
