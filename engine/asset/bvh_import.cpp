#include "deixis/asset/bvh_import.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

namespace dx {
namespace {

enum class Channel : uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

bool channel_from_name(std::string_view name, Channel* out) {
  auto equals = [&](std::string_view want) {
    if (name.size() != want.size()) return false;
    for (size_t i = 0; i < name.size(); ++i)
      if (std::tolower(static_cast<unsigned char>(name[i])) != want[i]) return false;
    return true;
  };
  static const std::pair<const char*, Channel> kNames[] = {
      {"xposition", Channel::kXpos}, {"yposition", Channel::kYpos}, {"zposition", Channel::kZpos},
      {"xrotation", Channel::kXrot}, {"yrotation", Channel::kYrot}, {"zrotation", Channel::kZrot}};
  for (const auto& [text, channel] : kNames)
    if (equals(text)) {
      *out = channel;
      return true;
    }
  return false;
}

struct JointChannels {
  int first = 0;                  // index of the joint's first number in a frame
  std::vector<Channel> channels;  // in file order
};

// A cursor over the text that counts lines, so every error can name one.
class Parser {
 public:
  Parser(std::string_view text, const std::string& source, const BvhImportOptions& options)
      : text_(text), source_(source), options_(options) {}

  Result<BvhData> run();

 private:
  template <class... Args>
  Error fail(fmt::format_string<Args...> format, Args&&... args) const {
    return make_error("{}:{}: {}", source_, line_, fmt::format(format, std::forward<Args>(args)...));
  }

  void skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') ++line_;
      else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') break;
      ++pos_;
    }
  }
  std::string_view token() {
    skip_space();
    const size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  // The rest of the current line, trimmed (joint names may hold spaces).
  std::string rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    std::string_view name = text_.substr(start, pos_ - start);
    while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.remove_suffix(1);
    return std::string(name);
  }
  bool number(float* out) {
    skip_space();
    const char* begin = text_.data() + pos_;
    const char* end = text_.data() + text_.size();
    if (begin != end && *begin == '+') ++begin;  // from_chars does not take a leading '+'
    const auto result = std::from_chars(begin, end, *out);
    if (result.ec != std::errc() || (result.ptr != end && !std::isspace(static_cast<unsigned char>(*result.ptr))))
      return false;
    pos_ = result.ptr - text_.data();
    return std::isfinite(*out);
  }
  Status expect(std::string_view want) {
    const auto got = token();
    if (got != want) return got.empty() ? fail("file ends where '{}' was expected", want)
                                        : fail("expected '{}', found '{}'", want, got);
    return {};
  }
  Status offset(glm::vec3* out) {
    if (auto s = expect("OFFSET"); !s) return s;
    for (int i = 0; i < 3; ++i)
      if (!number(&(*out)[i])) return fail("OFFSET needs three numbers");
    *out *= options_.scale;
    return {};
  }

  // Motion keeps one translation track, the root's. Many files (e.g. studio captures with a
  // static "joint_Root" above "Hips") animate the position of the root's only child instead.
  // When the first root has exactly one child and that child has position channels, the child's
  // offset from its rest position is moved onto the root: exact, since nothing else hangs off
  // the root. Returns that child, or -1.
  int folded_child() const {
    if (!options_.fold_child_translation) return -1;
    int child = -1;
    for (size_t j = 1; j < data_.skeleton.size(); ++j)
      if (data_.skeleton.parents[j] == 0) {
        if (child >= 0) return -1;
        child = static_cast<int>(j);
      }
    if (child < 0) return -1;
    for (Channel c : channels_[child].channels)
      if (c < Channel::kXrot) return child;
    return -1;
  }

  Status add_joint(std::string name, int parent, const glm::vec3& offset_value);
  Status hierarchy();
  Status motion();

  std::string_view text_;
  std::string source_;
  BvhImportOptions options_;
  size_t pos_ = 0;
  int line_ = 1;
  BvhData data_;
  std::vector<JointChannels> channels_;  // per joint
  std::set<std::string> names_;
};

Status Parser::add_joint(std::string name, int parent, const glm::vec3& offset_value) {
  if (static_cast<int>(data_.skeleton.size()) >= options_.max_joints)
    return fail("more than {} joints", options_.max_joints);
  if (name.empty()) name = fmt::format("joint{}", data_.skeleton.size());
  const std::string base = name;
  for (int k = 2; names_.count(name); ++k) name = fmt::format("{}_{}", base, k);  // names stay unique
  names_.insert(name);
  data_.skeleton.joint_names.push_back(std::move(name));
  data_.skeleton.parents.push_back(parent);
  Transform rest;
  rest.translation = offset_value;
  data_.skeleton.rest_local.push_back(rest);
  channels_.push_back({data_.channel_count, {}});
  return {};
}

// HIERARCHY ... up to MOTION. Nesting is tracked with an explicit stack, not recursion.
Status Parser::hierarchy() {
  if (auto s = expect("HIERARCHY"); !s) return s;
  std::vector<int> open;  // joints whose '{' is open
  for (;;) {
    const auto word = token();
    if (word.empty()) return fail("file ends inside the HIERARCHY section");
    if (word == "ROOT" || word == "JOINT") {
      if ((word == "ROOT") != open.empty())
        return fail("{}", word == "ROOT" ? "ROOT inside another joint" : "JOINT outside a ROOT");
      std::string name = rest_of_line();
      if (auto s = expect("{"); !s) return s;
      glm::vec3 at;
      if (auto s = offset(&at); !s) return s;
      if (auto s = add_joint(std::move(name), open.empty() ? Skeleton::kNoParent : open.back(), at); !s) return s;
      const int joint = static_cast<int>(data_.skeleton.size()) - 1;
      open.push_back(joint);
      if (auto s = expect("CHANNELS"); !s) return s;
      float count_value = 0;
      if (!number(&count_value) || count_value < 0 || count_value > 6 || count_value != std::floor(count_value))
        return fail("CHANNELS count must be a whole number from 0 to 6");
      for (int c = 0; c < int(count_value); ++c) {
        const auto name_token = token();
        Channel channel;
        if (!channel_from_name(name_token, &channel)) return fail("unknown channel '{}'", name_token);
        channels_[joint].channels.push_back(channel);
      }
      data_.channel_count += int(count_value);
    } else if (word == "End") {
      if (open.empty()) return fail("End Site outside a joint");
      if (auto s = expect("Site"); !s) return s;
      if (auto s = expect("{"); !s) return s;
      glm::vec3 at;
      if (auto s = offset(&at); !s) return s;
      if (auto s = expect("}"); !s) return s;
      if (options_.keep_end_sites)
        if (auto s = add_joint(data_.skeleton.joint_names[open.back()] + "_end", open.back(), at); !s) return s;
    } else if (word == "}") {
      if (open.empty()) return fail("'}}' without an open joint");
      open.pop_back();
    } else if (word == "MOTION") {
      if (!open.empty()) return fail("MOTION before joint '{}' is closed", data_.skeleton.joint_names[open.back()]);
      if (data_.skeleton.size() == 0) return fail("no joints before MOTION");
      return {};
    } else {
      return fail("unexpected '{}' in HIERARCHY", word);
    }
  }
}

Status Parser::motion() {
  if (auto s = expect("Frames:"); !s) return s;
  float frames_value = 0;
  if (!number(&frames_value) || frames_value < 0 || frames_value != std::floor(frames_value))
    return fail("Frames: needs a whole number");
  const int frames_line = line_;
  if (auto s = expect("Frame"); !s) return s;
  if (auto s = expect("Time:"); !s) return s;
  float frame_time = 0;
  if (!number(&frame_time) || !(frame_time > 0.0f)) return fail("Frame Time: must be a positive number");

  const uint64_t frames = static_cast<uint64_t>(frames_value);
  const uint64_t channels = data_.channel_count;
  // Each number takes at least two bytes ("0 "): a file cannot announce more frames than it can
  // hold, so the allocation below stays proportional to the file size.
  const uint64_t remaining = text_.size() - pos_;
  if (channels > 0 && frames > (remaining + 1) / (2 * channels)) {
    line_ = frames_line;
    return fail("Frames: {} with {} channels needs more data than the {} bytes left; the file is truncated",
                frames, channels, remaining);
  }
  const size_t joints = data_.skeleton.size();
  Motion& motion = data_.motion;
  motion.frame_rate = 1.0f / frame_time;
  motion.resize(frames, joints);
  data_.frame_time_s = frame_time;

  const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<float> values(channels);
  const int root = 0;  // the first ROOT drives the root translation
  const int folded = folded_child();
  for (uint64_t f = 0; f < frames; ++f) {
    for (uint64_t c = 0; c < channels; ++c)
      if (!number(&values[c])) {
        skip_space();
        return pos_ >= text_.size()
                   ? fail("file ends in frame {} of {} (channel {} of {}); the file is truncated", f + 1, frames,
                          c + 1, channels)
                   : fail("frame {}: '{}' is not a number", f + 1, token());
      }
    auto rotations = motion.frame_rotations(f);
    glm::vec3 root_position = data_.skeleton.rest_local[root].translation;
    for (size_t j = 0; j < joints; ++j) {
      glm::quat q(1.0f, 0.0f, 0.0f, 0.0f);
      const auto& joint = channels_[j];
      for (size_t k = 0; k < joint.channels.size(); ++k) {
        const float v = values[joint.first + k];
        const int axis = static_cast<int>(joint.channels[k]) % 3;
        if (joint.channels[k] >= Channel::kXrot) q = q * glm::angleAxis(radians(v), axes[axis]);
        else if (j == size_t(root)) root_position[axis] = v * options_.scale;
      }
      rotations[j] = q;
    }
    // The folded child's movement away from its OFFSET, carried by the root (see folded_child).
    if (folded >= 0) {
      glm::vec3 child = data_.skeleton.rest_local[folded].translation;
      const auto& joint = channels_[folded];
      for (size_t k = 0; k < joint.channels.size(); ++k)
        if (joint.channels[k] < Channel::kXrot)
          child[static_cast<int>(joint.channels[k])] = values[joint.first + k] * options_.scale;
      root_position += rotations[root] * (child - data_.skeleton.rest_local[folded].translation);
    }
    motion.root_translations[f] = root_position;
  }
  return {};
}

Result<BvhData> Parser::run() {
  if (auto s = hierarchy(); !s) return s.error();
  if (auto s = motion(); !s) return s.error();
  return std::move(data_);
}

}  // namespace

Result<BvhData> parse_bvh(std::string_view text, const std::string& source, const BvhImportOptions& options) {
  if (!(options.scale > 0.0f) || !std::isfinite(options.scale))
    return make_error("{}: unit scale {} must be positive", source, options.scale);
  Parser parser(text, source, options);
  auto data = parser.run();
  if (data) data->motion.name = std::filesystem::path(source).stem().string();
  return data;
}

Result<BvhData> load_bvh(const std::string& path, const BvhImportOptions& options) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return make_error("{}: no such file", path);
  const uint64_t size = std::filesystem::file_size(path, error);
  if (error) return make_error("{}: cannot read size: {}", path, error.message());
  if (size > options.max_file_bytes)
    return make_error("{}: {} bytes, more than the limit of {}", path, size, options.max_file_bytes);
  std::string text(size, '\0');
  std::ifstream in(path, std::ios::binary);
  if (!in || !in.read(text.data(), std::streamsize(size))) return make_error("{}: cannot read file", path);
  return parse_bvh(text, path, options);
}

Model bvh_to_model(BvhData data, const std::string& source_path) {
  Model model;
  model.source_path = source_path;
  model.skeleton = std::move(data.skeleton);
  if (data.motion.frame_count() > 0) model.animations.push_back(std::move(data.motion));
  return model;
}

}  // namespace dx
