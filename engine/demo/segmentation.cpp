#include "deixis/demo/segmentation.hpp"

// First version: the interface compiles and links; the segmenter follows.

namespace dx::demo {

struct StreamSegmenter::State {
  std::vector<Segment> finished;
  double last_time_s = -1e300;
};

StreamSegmenter::StreamSegmenter(const Skeleton& skeleton, const PointerRig& rig, SegmentationOptions options)
    : skeleton_(&skeleton), rig_(&rig), options_(options), state_(std::make_shared<State>()) {}

void StreamSegmenter::push(double time_s, const Pose&) {
  if (time_s > state_->last_time_s) state_->last_time_s = time_s;
}
std::vector<Segment> StreamSegmenter::take_segments() { return std::exchange(state_->finished, {}); }
void StreamSegmenter::reset() { state_ = std::make_shared<State>(); }
bool StreamSegmenter::at_rest() const { return true; }
bool StreamSegmenter::in_segment() const { return false; }
double StreamSegmenter::filtered_speed() const { return 0.0; }

nlohmann::ordered_json to_json(const SegmentationOptions&) { return nlohmann::ordered_json::object(); }
Result<SegmentationOptions> segmentation_from_json(const nlohmann::json&) { return SegmentationOptions{}; }
Result<SegmentationOptions> parse_segmentation(std::string_view, SegmentationOptions base) { return base; }

}  // namespace dx::demo
