#pragma once
// The vest file: which device channel feeds which body site, in which sensor frame, and how
// calibration runs. Strict JSON (unknown keys are errors naming their JSON path):
//
//   {"name": "paper",
//    "sites": [{"site": "spine", "channel": "spine", "device": "threespace", "frame": "miniahrs"},
//              {"site": "right_hand", "role": "rightHand", "channel": "unit4"}, ...],
//    "heading": "north",              // north | sensor | free (docs/vest.md)
//    "heading_site": "spine",
//    "countdown_s": 3,
//    "calibration_window_s": 0.5,     // the T-pose is the mean of the countdown's last 0.5 s
//    "glove": {"channel": "right_glove", "device": "glove5dt"}}
//
// A site's role (a VRM humanBone) defaults from its name (spine, chest, head, neck, pelvis,
// {left,right}_{upper_arm,forearm,hand,upper_leg,lower_leg,foot}); a site named after a role
// ("leftShoulder") is that role. `device` (a device plugin name) is optional: without it any
// device's channel of that name feeds the site. `frame` overrides the channel's own frame.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/core/error.hpp"

namespace dx::vest {

enum class HeadingMode {
  North,   // the performer faces North at calibration (the paper): no heading correction
  Sensor,  // the heading site's sensor gives the performer's facing at calibration
  Free,    // as Sensor, and afterwards the heading site's yaw drift is removed from every site
};
const char* to_string(HeadingMode mode);

struct Site {
  std::string name;     // "spine"
  std::string role;     // "spine" (VRM humanBone)
  std::string channel;  // the device channel's name
  std::string device;   // the device plugin's name, "" for any
  std::string frame;    // the sensor frame preset, "" for the channel's own
};

struct GloveBinding {
  std::string channel;
  std::string device;
};

struct VestFile {
  std::string name;
  std::vector<Site> sites;
  HeadingMode heading = HeadingMode::Sensor;
  std::string heading_site;  // a site name; "" when heading is North
  double countdown_s = 3.0;
  // The runtime calibrates on the mean of each sensor's readings over the countdown's last
  // calibration_window_s (all of it when the countdown is shorter; 0: its last reading alone).
  double calibration_window_s = 0.5;
  std::optional<GloveBinding> glove;

  const Site* site(std::string_view name) const;
};

// `source` names the text in errors (a file path).
Result<VestFile> parse_vest(std::string_view json_text, std::string_view source);
Result<VestFile> load_vest(const std::string& path);
// The role a site name stands for, or "" when it is neither an alias nor a role.
std::string site_role(std::string_view site_name);

}  // namespace dx::vest
