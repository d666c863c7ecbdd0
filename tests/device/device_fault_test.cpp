// Devices under faults, the short version of device_fault_soak (issue 13): each serial and
// network driver, through the PluginHost and DeviceManager, reads two emulated units for a
// few seconds while each unit gets every fault at least once (garbage, flipped bits, a
// truncated packet, a burst, silence, unplug/replug) plus random byte faults. The stream goes on, the
// probe's error counters rise, every outage recovers within 1 s, nothing crashes.
#include <gtest/gtest.h>

#include "fault_soak.hpp"
#include "support/plugins.hpp"

namespace {

using dx::test::Fault;
using dx::test::FaultSoakOptions;
using dx::test::FaultSoakReport;

FaultSoakOptions short_run(const std::string& driver) {
  FaultSoakOptions o;
  o.driver = driver;
  o.seconds = 4.5;
  o.units = 2;
  o.seed = 13;
  o.every_kind_first = true;
  o.plan.mean_interval_s = 1.5;
  o.plan.min_outage_s = 0.3;
  o.plan.max_outage_s = 0.8;
  o.plan.weights = {3, 3, 3, 2, 0, 0};  // random byte faults on top; the outages are the queued ones
  return o;
}

// `serial`: an unplugged port loses the device, so the host counts the loss and reopens it;
// a SlimeVR tracker that goes away leaves the server's socket (the device) open.
void expect_survived(const FaultSoakReport& r, bool serial) {
  SCOPED_TRACE(r.json());
  for (size_t k = 0; k < dx::test::kFaultKinds; ++k) {
    EXPECT_GE(r.injected()[k], r.units.size()) << dx::test::fault_name(static_cast<Fault>(k)) << " not injected in every unit";
  }
  for (size_t u = 0; u < r.units.size(); ++u) {
    // At least half of what a clean stream would have delivered in the run.
    EXPECT_GT(r.units[u].samples, static_cast<uint64_t>(r.options.rate_hz * r.wall_s / 2)) << "unit " << u;
  }
  EXPECT_GT(r.probe.driver_errors, 0u) << "the driver counted none of the damaged packets";
  if (serial) {
    EXPECT_GT(r.probe.errors, r.probe.driver_errors) << "the host counted no lost device";
    EXPECT_GE(r.probe.reopens, r.units.size()) << "every unit was unplugged once at least";
  }
  EXPECT_EQ(r.unrecovered(), 0u);
  EXPECT_LT(r.max_gap_s(), 1.0) << "a unit stopped delivering while its hardware was up";
  uint64_t interrupted = 0;
  for (const auto& u : r.units) interrupted += u.interrupted;
  EXPECT_GE(r.recoveries().size() + interrupted, r.outages() - r.units.size()) << "outages without a recovery";
  for (double s : r.recoveries()) EXPECT_LT(s, 1.0) << "recovery after the hardware came back";
}

void run_driver(const std::string& driver) {
  const auto report = dx::test::run_fault_soak(short_run(driver));
  ASSERT_TRUE(report.ok()) << report.error().message;
  expect_survived(*report, driver != "slimevr");
}

TEST(DeviceFaults, ThreeSpaceSurvivesEveryFault) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  run_driver("threespace");
}

TEST(DeviceFaults, Glove5dtSerialSurvivesEveryFault) {
  DEIXIS_REQUIRE_PLUGIN("glove5dt");
  run_driver("glove5dt");
}

TEST(DeviceFaults, SlimeVrSurvivesEveryFault) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  run_driver("slimevr");
}

}  // namespace
