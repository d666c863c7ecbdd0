// The threespace rig of the fault soak: one wired 3-Space unit per pseudo-terminal
// (tests/threespace/emulator.hpp), each behind a stable link that an unplug removes and a
// replug makes again, streaming its tared quaternion through its FaultInjector.
#include "fault_soak.hpp"
#include "threespace/emulator.hpp"

#include <set>

namespace dx::test {
namespace {

class ThreeSpaceRig final : public FaultRig {
 public:
  ThreeSpaceRig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors) : rate_hz_(o.rate_hz) {
    for (size_t u = 0; u < injectors.size(); ++u) {
      units_.push_back(std::make_unique<ThreeSpaceEmulator>(ThreeSpaceEmulator::Options{fault_link_path("threespace", u)}));
      FaultInjector* faults = injectors[u];
      units_.back()->set_packet_filter([faults](size_t, std::vector<uint8_t> packet, FaultInjector::Chunks& out) {
        faults->shape(std::move(packet), monotonic_now_ns(), out);
      });
    }
  }

  std::vector<std::string> specs() const override {
    std::vector<std::string> out;
    for (const auto& unit : units_) out.push_back("threespace port=" + unit->port() + " rate=" + std::to_string(rate_hz_));
    return out;
  }
  int unit_of(size_t spec_index, const dx_sample&) const override { return static_cast<int>(spec_index); }

  void set_line(size_t unit, FaultInjector::Line line) override {
    set_serial_line(*units_[unit], unit, line, unplugged_);
  }

 private:
  double rate_hz_;
  std::vector<std::unique_ptr<ThreeSpaceEmulator>> units_;
  std::set<size_t> unplugged_;
};

}  // namespace

std::unique_ptr<FaultRig> make_threespace_rig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors) {
  return std::make_unique<ThreeSpaceRig>(o, std::move(injectors));
}

}  // namespace dx::test
