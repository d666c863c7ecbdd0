#include "deixis/demo/session.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "deixis/anim/fk.hpp"

namespace dx::demo {
namespace {

struct CommandName {
  Command command;
  const char* name;
  uint32_t button;  // wiimote code; 0: no button (undo)
};
constexpr std::array<CommandName, 12> kCommands{{
    {Command::ToggleRecording, "toggle_recording", 0x0008},  // A
    {Command::PlayCandidate, "play_candidate", 0x0004},      // B
    {Command::Create, "create", 0x1000},                     // Plus
    {Command::Refine, "refine", 0x0002},                     // One
    {Command::Replace, "replace", 0x0001},                   // Two
    {Command::Delete, "delete", 0x0010},                     // Minus
    {Command::Discard, "discard", 0x0080},                   // Home
    {Command::Undo, "undo", 0},
    {Command::PreviousCluster, "previous_cluster", 0x0800},  // Up
    {Command::NextCluster, "next_cluster", 0x0400},          // Down
    {Command::PreviousExample, "previous_example", 0x0100},  // Left
    {Command::NextExample, "next_example", 0x0200},          // Right
}};

constexpr const char* kSegmentationKey = "segmentation";

// The per-cluster settings JSON with `segmentation` replaced.
std::string settings_with(const std::string& settings, const SegmentationOptions& options) {
  nlohmann::ordered_json json = nlohmann::ordered_json::parse(settings, nullptr, false);
  if (!json.is_object()) json = nlohmann::ordered_json::object();
  json[kSegmentationKey] = to_json(options);
  return json.dump();
}

Result<std::optional<SegmentationOptions>> stored_segmentation(const std::string& settings, const std::string& where) {
  const nlohmann::json json = nlohmann::json::parse(settings, nullptr, false);
  if (!json.is_object() || !json.contains(kSegmentationKey)) return std::optional<SegmentationOptions>{};
  auto options = segmentation_from_json(json[kSegmentationKey]);
  if (!options) return make_error("{}: settings.segmentation: {}", where, options.error().message);
  return std::optional<SegmentationOptions>(*options);
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  const float c = std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f);
  return glm::degrees(std::acos(c));
}

}  // namespace

const char* to_string(Command command) {
  for (const CommandName& c : kCommands)
    if (c.command == command) return c.name;
  return "unknown";
}

std::optional<Command> parse_command(std::string_view name) {
  for (const CommandName& c : kCommands)
    if (name == c.name) return c.command;
  return std::nullopt;
}

std::optional<Command> command_for_button(uint32_t code) {
  for (const CommandName& c : kCommands)
    if (c.button != 0 && c.button == code) return c.command;
  return std::nullopt;
}

const char* to_string(AutoAction action) {
  switch (action) {
    case AutoAction::None: return "none";
    case AutoAction::Create: return "create";
    case AutoAction::Refine: return "refine";
  }
  return "none";
}

Result<AutoAction> parse_auto_action(std::string_view name) {
  if (name == "none") return AutoAction::None;
  if (name == "create") return AutoAction::Create;
  if (name == "refine") return AutoAction::Refine;
  return make_error("--auto '{}': expected create, refine or none", name);
}

const char* to_string(SessionState state) {
  switch (state) {
    case SessionState::Ready: return "ready";
    case SessionState::Recording: return "recording";
    case SessionState::CandidateWaiting: return "candidate";
    case SessionState::Error: return "error";
  }
  return "ready";
}

// ---- opening -------------------------------------------------------------------------------

DemonstrationSession::DemonstrationSession(SessionOptions options, const Skeleton& skeleton, PointerRig rig,
                                           GestureDatabase db)
    : options_(std::move(options)), skeleton_(&skeleton), rig_(std::move(rig)), db_(std::move(db)),
      cluster_(options_.cluster) {}

DemonstrationSession::~DemonstrationSession() = default;

Result<std::unique_ptr<DemonstrationSession>> DemonstrationSession::open(const SessionOptions& options,
                                                                         const Skeleton& skeleton) {
  auto rig = make_pointer_rig(skeleton, options.arm);
  if (!rig) return make_error("demonstration on skeleton '{}': {}", options.skeleton_name, rig.error().message);
  auto db = GestureDatabase::open(options.db_path, DbOpenMode::kCreate);
  if (!db) return db.error();
  std::unique_ptr<DemonstrationSession> session(
      new DemonstrationSession(options, skeleton, std::move(*rig), std::move(*db)));
  if (options.stored_as) {
    auto stored_rig = make_pointer_rig(*options.stored_as->skeleton, options.arm);
    if (!stored_rig) return make_error("demonstration stored on skeleton '{}': {}", options.skeleton_name, stored_rig.error().message);
    session->stored_rig_ = std::move(*stored_rig);
  }
  if (Status s = session->reload_cluster_info(); !s) return s.error();
  SegmentationOptions segmentation;
  if (options.segmentation) {
    segmentation = *options.segmentation;
    if (session->info_) {
      if (Status s = session->set_segmentation(segmentation); !s) return s.error();
    }
  } else if (session->info_) {
    auto settings = session->db_.cluster_settings(session->cluster_);
    if (!settings) return settings.error();
    auto stored = stored_segmentation(*settings, fmt::format("{}: cluster '{}'", options.db_path, session->cluster_));
    if (!stored) return stored.error();
    if (*stored) segmentation = **stored;
  }
  session->segmenter_ = std::make_unique<StreamSegmenter>(*session->skeleton_, session->rig_, segmentation);
  session->recording_ = options.record_at_start;
  session->message_ = session->info_ ? fmt::format("cluster '{}': {} examples", session->cluster_,
                                                   session->info_->examples.size())
                                     : fmt::format("cluster '{}' is new: demonstrate, then create", session->cluster_);
  return session;
}

Status DemonstrationSession::reload_cluster_info() {
  auto clusters = db_.list_clusters();
  if (!clusters) return clusters.error();
  info_.reset();
  for (ClusterInfo& c : *clusters)
    if (c.name == cluster_) info_ = std::move(c);
  if (!info_ || selected_ >= int(info_->examples.size())) selected_ = -1;
  return {};
}

// ---- the stream ----------------------------------------------------------------------------

void DemonstrationSession::push(double time_s, const Pose& pose) {
  if (start_time_s_ < 0) start_time_s_ = options_.time_origin_s.value_or(time_s);
  if (!recording_) return;
  segmenter_->push(time_s, pose);
  for (Segment& segment : segmenter_->take_segments()) on_segment(std::move(segment));
}

void DemonstrationSession::on_segment(Segment segment) {
  SegmentRecord record;
  record.start_s = segment.start_s - start_time_s_;
  record.stroke_s = segment.stroke_s - start_time_s_;
  record.end_s = segment.end_s - start_time_s_;
  record.accepted = segment.accepted;
  record.reason = segment.reason;
  if (segment.accepted && !carry_to_stored_skeleton(segment)) {
    record.accepted = false;
    record.reason = segment.reason;
  }
  if (!segment.accepted) {
    message_ = fmt::format("segment at {:.1f} s rejected: {}", record.start_s, segment.reason);
    records_.push_back(std::move(record));
    return;
  }
  record.action = "candidate";
  records_.push_back(std::move(record));
  candidate_ = std::move(segment);
  candidate_record_ = records_.size() - 1;
  records_.back().alignment = candidate_alignment();
  message_ = fmt::format("candidate at {:.1f} s: stroke {:.2f} s into it", records_.back().start_s,
                         candidate_->stroke_time_s);
  if (options_.auto_action == AutoAction::None) return;
  const bool refine = options_.auto_action == AutoAction::Refine && example_count() > 0;
  auto done = store(refine ? Command::Refine : Command::Create, candidate_->end_s);
  if (!done) records_.back().reason = done.error().message;
}

// With a stored skeleton: the accepted segment's motion and stroke on it (stored_motion_,
// stored_stroke_), or the segment rejected with the reason it could not be carried over.
bool DemonstrationSession::carry_to_stored_skeleton(Segment& segment) {
  if (!options_.stored_as) return true;
  auto carried = options_.stored_as->convert(segment.motion);
  if (!carried) {
    segment.accepted = false;
    segment.reason = fmt::format("cannot carry it onto the cluster's skeleton '{}': {}", options_.skeleton_name,
                                 carried.error().message);
    return false;
  }
  stored_motion_ = std::move(*carried);
  stored_stroke_ = pointing_at(stored_skeleton(), *stored_rig_, stored_motion_, segment.stroke_time_s);
  return true;
}

const Skeleton& DemonstrationSession::stored_skeleton() const {
  return options_.stored_as ? *options_.stored_as->skeleton : *skeleton_;
}
const Motion& DemonstrationSession::stored_motion() const {
  return options_.stored_as ? stored_motion_ : candidate_->motion;
}
const glm::vec3& DemonstrationSession::stored_direction() const {
  return options_.stored_as ? stored_stroke_.direction : candidate_->stroke.direction;
}

std::optional<Alignment> DemonstrationSession::candidate_alignment() const {
  if (!candidate_ || !info_ || info_->stroke_time_s <= 0 || info_->duration_s <= info_->stroke_time_s) return std::nullopt;
  const double stroke = candidate_->stroke_time_s;
  const double after = candidate_->motion.duration() - stroke;
  if (stroke <= 0 || after <= 0) return std::nullopt;
  const double a = info_->stroke_time_s / stroke;
  const double b = (info_->duration_s - info_->stroke_time_s) / after;
  return Alignment{stroke - info_->stroke_time_s, std::max({a, 1 / a, b, 1 / b})};
}

// ---- commands ------------------------------------------------------------------------------

SessionState DemonstrationSession::state() const {
  if (error_) return SessionState::Error;
  if (candidate_) return SessionState::CandidateWaiting;  // also while recording goes on: a decision waits
  if (recording_) return SessionState::Recording;
  return SessionState::Ready;
}

Result<std::string> DemonstrationSession::command(Command command, double time_s) {
  if (command != Command::Delete) delete_armed_at_.reset();
  Result<std::string> done = std::string();
  switch (command) {
    case Command::ToggleRecording:
      recording_ = !recording_;
      if (!recording_) segmenter_->reset();
      done = recording_ ? std::string("recording: demonstrate a pointing gesture") : std::string("recording stopped");
      break;
    case Command::PlayCandidate:
      if (candidate_) done = std::string("playing the candidate");
      else done = make_error("no candidate to play");
      break;
    case Command::Discard:
      if (candidate_) records_[candidate_record_].action = "none";
      if (candidate_) done = std::string("candidate discarded");
      else done = make_error("no candidate to discard");
      candidate_.reset();
      break;
    case Command::PreviousCluster: done = select_cluster(-1); break;
    case Command::NextCluster: done = select_cluster(+1); break;
    case Command::PreviousExample: done = select_example(-1); break;
    case Command::NextExample: done = select_example(+1); break;
    default: done = store(command, time_s); break;
  }
  error_ = !done;
  message_ = done ? *done : done.error().message;
  return done;
}

Result<std::string> DemonstrationSession::store(Command command, double time_s) {
  Result<std::string> done = std::string();
  switch (command) {
    case Command::Create: done = create_example(); break;
    case Command::Refine: done = refine_nearest(); break;
    case Command::Replace: done = replace_example(); break;
    case Command::Delete: done = delete_selected(time_s); break;
    case Command::Undo: {
      auto undone = db_.undo_last_change();
      if (undone) stored(*undone);
      else return database_failed("undo", undone.error().message);
      done = std::move(undone);
      break;
    }
    default: return make_error("'{}' is not a database change", to_string(command));
  }
  if (!done) return done;
  if (Status s = reload_cluster_info(); !s) return s.error();
  return done;
}

Error DemonstrationSession::database_failed(std::string_view what, const std::string& why) {
  database_error_ = fmt::format("{} failed: {}", what, why);
  return Error{database_error_};
}

void DemonstrationSession::stored(const std::string& what) {
  ++generation_;
  message_ = what;
}

Result<std::string> DemonstrationSession::create_example() {
  if (!candidate_) return make_error("no candidate: demonstrate a gesture first (A starts recording)");
  ExampleInput input;
  input.cluster = cluster_;
  input.gesture = options_.gesture;
  input.arm = options_.arm;
  input.name = next_example_name();
  input.skeleton_name = options_.skeleton_name;
  input.skeleton = &stored_skeleton();
  input.motion = &stored_motion();
  input.stroke_time_s = candidate_->stroke_time_s;
  const bool new_cluster = !info_;
  auto added = db_.add_example(input);
  if (!added) return database_failed("create", added.error().message);
  if (new_cluster) {  // the segmentation in use becomes the new cluster's
    if (Status s = db_.set_cluster_settings(cluster_, settings_with("{}", segmenter_->options())); !s) return s.error();
  }
  records_[candidate_record_].action = "create";
  records_[candidate_record_].example = added->name;
  candidate_.reset();
  const std::string what = fmt::format("created '{}' in cluster '{}'", added->name, cluster_);
  stored(what);
  return what;
}

Result<std::string> DemonstrationSession::refine_nearest() {
  if (!candidate_) return make_error("no candidate: demonstrate a gesture first (A starts recording)");
  const int nearest = nearest_example(stored_direction());
  if (nearest < 0) return make_error("no example to refine in cluster '{}': create one first (Plus)", cluster_);
  const std::string name = info_->examples[size_t(nearest)].name;
  const float gap = angle_deg(stored_direction(), info_->examples[size_t(nearest)].stroke.direction);
  auto refined = db_.refine_example(cluster_, name, stored_skeleton(), stored_motion(), candidate_->stroke_time_s);
  if (!refined) return database_failed("refine", refined.error().message);
  records_[candidate_record_].action = "refine";
  records_[candidate_record_].example = name;
  candidate_.reset();
  const std::string what = fmt::format("refined '{}' ({:.0f} deg from the candidate; {} demonstrations)", name, gap,
                                       refined->demonstrations);
  stored(what);
  return what;
}

Result<std::string> DemonstrationSession::replace_example() {
  if (!candidate_) return make_error("no candidate: demonstrate a gesture first (A starts recording)");
  const int index = selected_ >= 0 ? selected_ : nearest_example(stored_direction());
  if (index < 0) return make_error("no example to replace in cluster '{}': create one first (Plus)", cluster_);
  const std::string name = info_->examples[size_t(index)].name;
  ExampleInput input;
  input.cluster = cluster_;
  input.gesture = options_.gesture;
  input.arm = options_.arm;
  input.name = name;
  input.skeleton_name = options_.skeleton_name;
  input.skeleton = &stored_skeleton();
  input.motion = &stored_motion();
  input.stroke_time_s = candidate_->stroke_time_s;
  auto replaced = db_.replace_example(name, input);
  if (!replaced) return database_failed("replace", replaced.error().message);
  records_[candidate_record_].action = "replace";
  records_[candidate_record_].example = name;
  candidate_.reset();
  const std::string what = fmt::format("replaced '{}' with the candidate", name);
  stored(what);
  return what;
}

Result<std::string> DemonstrationSession::delete_selected(double time_s) {
  if (selected_ < 0 || !info_) return make_error("no example selected: choose one with Left/Right first");
  const std::string name = info_->examples[size_t(selected_)].name;
  if (!delete_armed_at_ || time_s - *delete_armed_at_ > options_.delete_confirm_s) {
    delete_armed_at_ = time_s;
    return fmt::format("press delete (Minus) again within {:.0f} s to delete '{}'", options_.delete_confirm_s, name);
  }
  delete_armed_at_.reset();
  if (Status s = db_.remove_example(cluster_, name); !s) return database_failed("delete", s.message());
  selected_ = -1;
  const std::string what = fmt::format("deleted '{}' from cluster '{}'", name, cluster_);
  stored(what);
  return what;
}

Result<std::string> DemonstrationSession::select_cluster(int step) {
  const std::vector<std::string> names = cluster_names();
  if (names.empty()) return make_error("the database has no clusters yet");
  auto it = std::find(names.begin(), names.end(), cluster_);
  const int n = int(names.size());
  const int at = it == names.end() ? 0 : int(it - names.begin());
  cluster_ = names[size_t(((at + step) % n + n) % n)];
  selected_ = -1;
  if (Status s = reload_cluster_info(); !s) return s.error();
  return fmt::format("cluster '{}' ({} examples)", cluster_, example_count());
}

Result<std::string> DemonstrationSession::select_example(int step) {
  const int n = int(example_count());
  if (n == 0) return make_error("cluster '{}' has no examples", cluster_);
  selected_ = selected_ < 0 ? (step > 0 ? 0 : n - 1) : ((selected_ + step) % n + n) % n;
  return fmt::format("selected '{}'", info_->examples[size_t(selected_)].name);
}

// ---- queries -------------------------------------------------------------------------------

int DemonstrationSession::nearest_example(const glm::vec3& direction) const {
  int best = -1;
  float best_deg = 1e9f;
  for (size_t i = 0; info_ && i < info_->examples.size(); ++i) {
    const float d = angle_deg(direction, info_->examples[i].stroke.direction);
    if (d < best_deg) best_deg = d, best = int(i);
  }
  return best;
}

std::string DemonstrationSession::next_example_name() const {
  for (int i = 1;; ++i) {
    const std::string name = fmt::format("demo_{:03d}", i);
    const bool used = info_ && std::any_of(info_->examples.begin(), info_->examples.end(),
                                           [&](const ExampleInfo& e) { return e.name == name; });
    if (!used) return name;
  }
}

std::vector<std::string> DemonstrationSession::cluster_names() const {
  std::vector<std::string> names;
  if (auto clusters = db_.list_clusters())
    for (const ClusterInfo& c : *clusters) names.push_back(c.name);
  if (std::find(names.begin(), names.end(), cluster_) == names.end()) names.push_back(cluster_);
  std::sort(names.begin(), names.end());
  return names;
}

std::string DemonstrationSession::selected_example_name() const {
  return info_ && selected_ >= 0 ? info_->examples[size_t(selected_)].name : std::string();
}

std::vector<glm::vec3> DemonstrationSession::coverage() const {
  std::vector<glm::vec3> directions;
  for (size_t i = 0; info_ && i < info_->examples.size(); ++i)
    directions.push_back(glm::normalize(info_->examples[i].stroke.direction));
  return directions;
}

glm::vec3 DemonstrationSession::shoulder_rest() const {
  const std::vector<glm::mat4> model = model_matrices(*skeleton_, Pose::rest(*skeleton_));
  return glm::vec3(model[size_t(rig_.chain.upper_arm)][3]);
}

const SegmentationOptions& DemonstrationSession::segmentation() const { return segmenter_->options(); }

Status DemonstrationSession::set_segmentation(const SegmentationOptions& options) {
  if (info_) {
    auto settings = db_.cluster_settings(cluster_);
    if (!settings) return settings.error();
    if (Status s = db_.set_cluster_settings(cluster_, settings_with(*settings, options)); !s) return s;
  }
  if (segmenter_) segmenter_ = std::make_unique<StreamSegmenter>(*skeleton_, rig_, options);
  return {};
}

}  // namespace dx::demo
