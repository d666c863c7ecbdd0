// The runtime's T-pose calibration (vest_calibrate) on a noisy simulated vest, headless as
// `deixis demonstrate` runs it: the mean of the countdown's last calibration_window_s leaves a
// much smaller constant offset in the mapped joints than the countdown's last reading alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "deixis/core/quat.hpp"
#include "deixis/runtime/systems.hpp"
#include "deixis/vest/simulated_vest.hpp"
#include "runtime_test_util.hpp"

namespace dx::runtime {
namespace {

const std::string kMotion = std::string(DEIXIS_SOURCE_DIR) + "/tests/vest_sim/data/wave.bvh";
constexpr double kRateHz = 120.0;
// The stream: T-pose for 1.5 s (calibration requested at 0.2 s, a 1 s countdown: taken at
// 1.2 s), then the clip's first frame held for 2 s, where the offset is measured.
constexpr double kTPoseS = 1.5, kSettleS = 2.0, kCalibrateAtS = 0.2, kCountdownS = 1.0;

std::string sim_config(int seed) {
  char text[160];
  std::snprintf(text, sizeof(text), "clock=virtual rate=%.0f noise_deg=1 seed=%d tpose_s=%.1f settle_s=%.1f", kRateHz,
                seed, kTPoseS, kSettleS);
  return std::string(text) + " motion=" + kMotion;
}

struct CalibrationRun {
  std::string message;
  // Per sensed site: the angle of the mean over the hold of mapped * truth^-1 (model space),
  // i.e. the constant offset the calibration left; the per-sample noise averages out.
  std::vector<double> offset_deg;
};

// The systems `deixis demonstrate` runs (device input, calibration, mapping) on the simulated
// vest's own skeleton, stepped at the vest's rate in virtual time.
CalibrationRun run_calibration(PluginHost& host, const vest::SimulatedVest& truth, int seed, double window_s) {
  DeviceManager manager(host);
  ecs::ClockConfig clock;
  clock.step_hz = kRateHz;
  clock.deterministic = true;
  ecs::World world(clock);
  world.set_resource<Devices>(Devices{&manager, {}, {}, true});
  VestSettings settings{default_vest(), false, kCalibrateAtS};
  settings.vest.countdown_s = kCountdownS;
  settings.vest.calibration_window_s = window_s;
  world.set_resource<VestSettings>(std::move(settings));
  const ecs::Entity character = world.create();
  world.add(character, Character{-1, glm::mat4(1.0f), &truth.skeleton(), nullptr});
  world.add(character, CharacterPose{});
  world.add_system(ecs::Phase::Input, "device_poll", device_poll);
  world.add_system(ecs::Phase::Input, "device_lifecycle", device_lifecycle);
  world.add_system(ecs::Phase::Animate, "animation_playback", animation_playback);  // the rest pose first
  world.add_system(ecs::Phase::Animate, "vest_calibrate", vest_calibrate);
  world.add_system(ecs::Phase::Animate, "device_drive", device_drive);
  auto spec = DeviceSpec::parse("sim_device " + sim_config(seed));
  EXPECT_TRUE(spec) << spec.error().message;
  if (!spec) return {};
  manager.open(*spec, 0);

  std::vector<std::vector<glm::quat>> errors;  // per site, one per held step
  while (world.clock().time_seconds() < kTPoseS + kSettleS - 0.1) {
    world.progress(1.0 / kRateHz);
    const double t = world.clock().time_seconds();
    const DeviceDrive* drive = world.get<DeviceDrive>(character);
    const CharacterPose* pose = world.get<CharacterPose>(character);
    if (t < kTPoseS + 0.1 || !drive || drive->state != DeviceDrive::State::Calibrated) continue;
    if (!pose || std::string(pose->source) != "device") continue;  // not driven: no mapped pose to compare
    const std::vector<glm::quat> mapped = vest::model_rotations(truth.skeleton(), pose->local_rotations);
    const std::vector<glm::quat> expected = vest::model_rotations(truth.skeleton(), truth.local_pose(t));
    errors.resize(drive->sites.size());
    for (size_t i = 0; i < drive->sites.size(); ++i) {
      const size_t joint = size_t(drive->sites[i].joint);
      errors[i].push_back(mapped[joint] * glm::inverse(expected[joint]));
    }
  }
  CalibrationRun run;
  const DeviceDrive* drive = world.get<DeviceDrive>(character);
  EXPECT_TRUE(drive && drive->state == DeviceDrive::State::Calibrated) << (drive ? drive->message : "no drive");
  if (!drive) return run;
  run.message = drive->message;
  for (const std::vector<glm::quat>& site : errors) {
    const std::vector<float> weights(site.size(), 1.0f);
    run.offset_deg.push_back(rotation_distance_deg(glm::quat(1, 0, 0, 0), blend_rotations(site, weights)));
  }
  EXPECT_EQ(run.offset_deg.size(), 5u) << "the paper's five sites, each held for " << kSettleS << " s";
  return run;
}

double rms(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / double(values.size()));
}

// The N of the calibration message's "(N steps)" (-1 without it).
int steps_averaged(const std::string& message) {
  const size_t at = message.find(" steps)");
  const size_t open = message.rfind('(', at);
  return at == std::string::npos || open == std::string::npos ? -1 : std::atoi(message.c_str() + open + 1);
}

// With 1 deg of sensor noise, one reading leaves about 1 deg of offset in every sensed joint
// (its noise); the mean of the countdown's last 0.5 s (61 steps at 120 Hz) about 1/sqrt(61) of it.
TEST(VestCalibration, AveragingTheCountdownsLastHalfSecondShrinksTheNoiseOffset) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test::test_host();
  constexpr double kBoundDeg = 0.4;
  std::vector<double> one_sample_all;
  for (int seed : {1, 2, 3}) {
    vest::SimulatedVestOptions options;
    options.tpose_s = kTPoseS;
    options.settle_s = kSettleS;
    auto truth = vest::SimulatedVest::load(kMotion, vest::default_sim_vest(), options);
    ASSERT_TRUE(truth) << truth.error().message;
    const CalibrationRun averaged = run_calibration(*host, *truth, seed, vest::VestFile{}.calibration_window_s);
    const CalibrationRun one_sample = run_calibration(*host, *truth, seed, 0.0);
    std::printf("seed %d: residual offset rms over the sites %.3f deg (window 0.5 s), %.3f deg (one reading)\n", seed,
                rms(averaged.offset_deg), rms(one_sample.offset_deg));
    EXPECT_LT(rms(averaged.offset_deg), kBoundDeg) << "seed " << seed << ": " << averaged.message;
    for (double offset : averaged.offset_deg) EXPECT_LT(offset, 2 * kBoundDeg) << "seed " << seed;
    EXPECT_NE(averaged.message.find("on their mean over the countdown's last 0.50 s"), std::string::npos) << averaged.message;
    EXPECT_NEAR(steps_averaged(averaged.message), 0.5 * kRateHz + 1, 1) << averaged.message;
    EXPECT_NE(one_sample.message.find("on the countdown's last reading"), std::string::npos) << one_sample.message;
    one_sample_all.insert(one_sample_all.end(), one_sample.offset_deg.begin(), one_sample.offset_deg.end());
  }
  // The bound means something: one reading's calibration is well above it.
  EXPECT_GT(rms(one_sample_all), 2 * kBoundDeg);
}

}  // namespace
}  // namespace dx::runtime
