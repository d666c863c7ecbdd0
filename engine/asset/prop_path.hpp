#pragma once
// Where a scenario stores a glTF prop it is given: one check shared by `deixis scenario add
// --model` (engine/app/commands/scenario.cpp) and the editor's Place prop (engine/editor), so
// that both refuse what the loader would refuse, with the same words.
#include <string>

#include "deixis/core/error.hpp"

namespace dx {

// The path of prop `file` (absolute, or relative to the current folder) as the scenario at
// `scenario_file` stores it: relative to the scenario's folder, inside its content folder
// (content_root.hpp), a file that loads as glTF/GLB. `field` names the input in errors
// ("--model", "prop").
Result<std::string> prop_path_for(const std::string& scenario_file, const std::string& field, const std::string& file);

}  // namespace dx
