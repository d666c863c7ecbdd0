// make_gestures: writes the default gesture database (content/gestures/default.db): a `point`
// cluster for the right arm of the default trainer, with demonstrations that cover left,
// centre and right, high, middle and low, near and far targets, in varied speeds and styles.
//   make_gestures [--character content/characters/trainer.glb] [--out content/gestures/default.db]
//                 [--seed N] [--extra N]
// Deterministic: the same inputs give the same bytes (fixed seed, std::mt19937 drawn by hand
// instead of std:: distributions, no timestamps; the file is written fresh and VACUUMed).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "deixis/asset/gltf_import.hpp"
#include "deixis/gesture/database.hpp"
#include "pointing_synth.hpp"

namespace {

using dx::gestures::PointingSpec;

struct Options {
  std::string character = "content/characters/trainer.glb";
  std::string out = "content/gestures/default.db";
  uint32_t seed = 20260214;
  int extra = 6;  // random targets beyond the 3 x 3 x 2 grid
};

// Uniform in [lo, hi) from mt19937's specified output (std:: distributions differ between
// standard libraries; this does not).
struct Random {
  std::mt19937 engine;
  explicit Random(uint32_t seed) : engine(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * (engine() / 4294967296.0); }
};

// A target at `azimuth_deg` (0 ahead, + towards the character's left), height above the
// floor and horizontal distance from the character.
glm::vec3 target_at(double azimuth_deg, double height, double distance) {
  const double a = azimuth_deg * 3.14159265358979323846 / 180.0;
  return glm::vec3(float(distance * std::sin(a)), float(height), float(distance * std::cos(a)));
}

// Speed and style of one demonstration.
void vary_style(PointingSpec& spec, Random& r, bool near) {
  spec.lead = r.uniform(0.2, 0.45);
  spec.rise = r.uniform(0.55, 1.0);
  spec.hold = r.uniform(0.25, 0.55);
  spec.back = r.uniform(0.7, 1.15);
  spec.tail = r.uniform(0.15, 0.35);
  spec.head_lead = r.uniform(0.05, 0.15);
  spec.elbow_flexion_deg = float(near ? r.uniform(20.0, 40.0) : r.uniform(4.0, 16.0));
  spec.swivel_deg = float(r.uniform(-12.0, 12.0));
  spec.torso = float(r.uniform(0.6, 1.3));
  spec.clavicle = float(r.uniform(0.7, 1.2));
  spec.arm_hang_deg = float(r.uniform(74.0, 82.0));
}

std::vector<PointingSpec> demonstrations(const Options& options) {
  Random r(options.seed);
  std::vector<PointingSpec> specs;
  struct Side { const char* name; double azimuth; };
  struct Height { const char* name; double metres; };
  struct Range { const char* name; double metres; bool near; };
  const Side sides[] = {{"right", -50.0}, {"centre", 0.0}, {"left", 35.0}};
  const Height heights[] = {{"high", 2.1}, {"middle", 1.25}, {"low", 0.35}};
  const Range ranges[] = {{"near", 1.4, true}, {"far", 3.0, false}};
  for (const auto& side : sides)
    for (const auto& height : heights)
      for (const auto& range : ranges) {
        PointingSpec spec;
        spec.name = std::string("point_") + side.name + "_" + height.name + "_" + range.name;
        spec.target = target_at(side.azimuth + r.uniform(-8.0, 8.0), height.metres + r.uniform(-0.15, 0.15),
                                range.metres + r.uniform(-0.2, 0.2));
        vary_style(spec, r, range.near);
        specs.push_back(spec);
      }
  for (int i = 0; i < options.extra; ++i) {
    PointingSpec spec;
    char name[32];
    std::snprintf(name, sizeof name, "point_extra_%02d", i + 1);
    spec.name = name;
    const double distance = r.uniform(1.2, 3.5);
    spec.target = target_at(r.uniform(-60.0, 40.0), r.uniform(0.3, 2.2), distance);
    vary_style(spec, r, distance < 2.0);
    specs.push_back(spec);
  }
  return specs;
}

int run(const Options& options) {
  dx::GltfImportOptions import;
  import.decode_images = false;
  import.load_animations = false;
  auto model = dx::load_gltf(options.character, import);
  if (!model) {
    std::fprintf(stderr, "make_gestures: %s\n", model.error().message.c_str());
    return 1;
  }
  const dx::Skeleton& skeleton = model->skeleton;
  auto joints = dx::gestures::TrainerJoints::find(skeleton);
  if (!joints) {
    std::fprintf(stderr, "make_gestures: %s: %s\n", options.character.c_str(), joints.error().message.c_str());
    return 1;
  }
  auto rig = dx::make_pointer_rig(skeleton, dx::Arm::kRight, {}, dx::humanoid_options_from_extras(model->extras));
  if (!rig) {
    std::fprintf(stderr, "make_gestures: %s: %s\n", options.character.c_str(), rig.error().message.c_str());
    return 1;
  }

  // Written fresh under a temporary name, then renamed: the same operations every run give
  // the same file, and a failed run never leaves a half-built database at --out.
  const std::string temporary = options.out + ".tmp";
  std::error_code error;
  std::filesystem::remove(temporary, error);
  auto db = dx::GestureDatabase::open(temporary, dx::DbOpenMode::kCreate);
  if (!db) {
    std::fprintf(stderr, "make_gestures: %s\n", db.error().message.c_str());
    return 1;
  }
  float worst_miss = 0.0f;
  const auto specs = demonstrations(options);
  for (const auto& spec : specs) {
    dx::Motion motion;
    float miss = 0.0f;
    dx::gestures::SynthesizePointingJob job{&skeleton, &*joints, &*rig, spec, &motion, &miss};
    if (!job.Run()) {
      std::fprintf(stderr, "make_gestures: %s: synthesis failed\n", spec.name.c_str());
      return 1;
    }
    worst_miss = std::max(worst_miss, miss);
    dx::ExampleInput input;
    input.cluster = "point";
    input.gesture = "point";
    input.arm = dx::Arm::kRight;
    input.name = spec.name;
    input.skeleton_name = "trainer";
    input.skeleton = &skeleton;
    input.motion = &motion;
    auto added = db->add_example(input);
    if (!added) {
      std::fprintf(stderr, "make_gestures: %s\n", added.error().message.c_str());
      return 1;
    }
  }
  // A shipped database has nothing to undo: the user's first Undo must not remove its examples.
  if (auto status = db->clear_history(); !status) {
    std::fprintf(stderr, "make_gestures: %s\n", status.message().c_str());
    return 1;
  }
  if (auto status = db->vacuum(); !status) {
    std::fprintf(stderr, "make_gestures: %s\n", status.message().c_str());
    return 1;
  }
  db = dx::Error{"closed"};  // close before renaming
  std::filesystem::rename(temporary, options.out, error);
  if (error) {
    std::fprintf(stderr, "make_gestures: %s: cannot write (%s)\n", options.out.c_str(), error.message().c_str());
    return 1;
  }
  std::printf("make_gestures: wrote %s (%zu examples, finger ray within %.2f mm of each target)\n",
              options.out.c_str(), specs.size(), worst_miss * 1000.0f);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (arg == "--help" || arg == "-h") {
      std::printf("usage: make_gestures [--character FILE.glb] [--out FILE.db] [--seed N] [--extra N]\n"
                  "  writes the default point cluster; defaults %s -> %s\n",
                  options.character.c_str(), options.out.c_str());
      return 0;
    }
    const char* v = nullptr;
    if (arg == "--character" && (v = value())) options.character = v;
    else if (arg == "--out" && (v = value())) options.out = v;
    else if (arg == "--seed" && (v = value())) options.seed = uint32_t(std::strtoul(v, nullptr, 10));
    else if (arg == "--extra" && (v = value())) options.extra = std::atoi(v);
    else {
      std::fprintf(stderr, "make_gestures: unknown or incomplete argument '%s' (try --help)\n", arg.c_str());
      return 2;
    }
  }
  return run(options);
}
