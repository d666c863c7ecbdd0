// The stream segmenter (engine/demo/segmentation.hpp) on the default trainer's mapped stream:
// five sites at 120 Hz (target: under 0.2 ms per sample). Poses are made beforehand, so only
// the segmentation is timed: the resampler, the arm chain's FK, the filters, the rest state
// machine and, at each segment's end, the stroke analysis and the candidate motion.
#include <benchmark/benchmark.h>

#include <random>

#include "deixis/asset/load_model.hpp"
#include "deixis/demo/segmentation.hpp"

namespace {

using namespace dx;

struct TrainerStream {
  Skeleton skeleton;
  PointerRig rig;
  std::vector<Pose> poses;  // 120 Hz: rest 1 s, a pointing gesture 1.5 s, rest 1.5 s

  explicit TrainerStream(bool gestures) {
    auto model = load_model(std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb");
    if (!model) throw std::runtime_error(model.error().message);
    skeleton = model->skeleton;
    auto made = make_pointer_rig(skeleton, Arm::kRight);
    if (!made) throw std::runtime_error(made.error().message);
    rig = *made;
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, glm::radians(0.6f));  // ~1 degree per sensor
    const Pose rest = Pose::rest(skeleton);
    for (int k = 0; k < 480; ++k) {
      const double t = k / 120.0 - 1.0;
      const double s = std::clamp(t < 0.7 ? t / 0.7 : 1.0 - (t - 0.7) / 0.8, 0.0, 1.0);
      const double phase = gestures ? s * s * s * (10.0 - 15.0 * s + 6.0 * s * s) : 0.0;
      Pose pose = rest;
      // The upper arm swings about an axis across its bone; both arm joints jitter.
      const glm::vec3 bone = skeleton.rest_local[size_t(rig.chain.lower_arm)].translation;
      const glm::vec3 across = glm::normalize(glm::cross(bone, std::abs(bone.y) < 0.9f * glm::length(bone)
                                                                  ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0)));
      for (int joint : {rig.chain.upper_arm, rig.chain.lower_arm}) {
        const float angle = joint == rig.chain.upper_arm ? float(phase) * glm::radians(80.0f) : 0.0f;
        const glm::quat jitter = glm::quat(glm::vec3(noise(rng), noise(rng), noise(rng)));
        glm::quat& q = pose.local_rotations[size_t(joint)];
        q = glm::normalize(jitter * q * glm::angleAxis(angle, across));
      }
      poses.push_back(std::move(pose));
    }
  }
};

void run_stream(benchmark::State& state, const TrainerStream& stream) {
  demo::StreamSegmenter segmenter(stream.skeleton, stream.rig);
  double t = 0.0;
  size_t segments = 0;
  for (auto _ : state) {
    for (const Pose& pose : stream.poses) {
      segmenter.push(t, pose);
      t += 1.0 / 120.0;
    }
    segments += segmenter.take_segments().size();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(stream.poses.size()));
  state.counters["segments_per_pass"] = double(segments) / double(state.iterations());
  state.counters["ns_per_sample"] = benchmark::Counter(
      double(state.iterations()) * double(stream.poses.size()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// A gesture every 4 s (the stroke analysis and the candidate copy included).
void BM_StreamSegmenterGestures(benchmark::State& state) {
  static const TrainerStream stream(true);
  run_stream(state, stream);
}
BENCHMARK(BM_StreamSegmenterGestures)->Unit(benchmark::kMicrosecond);

// The steady cost while the performer rests.
void BM_StreamSegmenterRest(benchmark::State& state) {
  static const TrainerStream stream(false);
  run_stream(state, stream);
}
BENCHMARK(BM_StreamSegmenterRest)->Unit(benchmark::kMicrosecond);

}  // namespace
