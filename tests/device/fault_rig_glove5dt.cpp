// The glove5dt rig of the fault soak: one serial Data Glove 5 per pseudo-terminal
// (tests/glove5dt/glove_rig.hpp), paced at the soak's rate, each behind a stable link; its
// packets go through its FaultInjector. A replugged glove waits for the driver's handshake.
#include <set>

#include "fault_soak.hpp"
#include "glove5dt/glove_rig.hpp"

namespace dx::test {
namespace {

class GloveRig final : public FaultRig {
 public:
  GloveRig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors) {
    GloveEmulator::Options options;
    options.period_us = static_cast<int>(1e6 / o.rate_hz);
    for (size_t u = 0; u < injectors.size(); ++u) {
      ports_.push_back(std::make_unique<PseudoTerminal>(fault_link_path("glove5dt", u)));
      gloves_.push_back(std::make_unique<GloveEmulator>(*ports_.back(), options));
      FaultInjector* faults = injectors[u];
      gloves_.back()->set_packet_filter([faults](std::vector<uint8_t> packet, FaultInjector::Chunks& out) {
        faults->shape(std::move(packet), monotonic_now_ns(), out);
      });
    }
  }
  ~GloveRig() override { gloves_.clear(); }  // before their ports

  std::vector<std::string> specs() const override {
    std::vector<std::string> out;
    for (const auto& port : ports_) out.push_back("glove5dt port=" + port->port());
    return out;
  }
  // A frame is a flexion sample (channel 0) and a tilt sample (1): count the frame once.
  int unit_of(size_t spec_index, const dx_sample& s) const override {
    return s.channel == 0 ? static_cast<int>(spec_index) : -1;
  }

  void set_line(size_t unit, FaultInjector::Line line) override {
    set_serial_line(*gloves_[unit], unit, line, unplugged_);
  }

 private:
  std::vector<std::unique_ptr<PseudoTerminal>> ports_;
  std::vector<std::unique_ptr<GloveEmulator>> gloves_;
  std::set<size_t> unplugged_;
};

}  // namespace

std::unique_ptr<FaultRig> make_glove5dt_rig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors) {
  return std::make_unique<GloveRig>(o, std::move(injectors));
}

}  // namespace dx::test
