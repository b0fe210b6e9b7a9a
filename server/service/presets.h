#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace ipp::service {

// Named planner presets, shipped as YAML overlays (server/service/presets/)
// over the paper's defaults.
inline constexpr std::string_view kDefaultPreset = "reconstruction";

std::vector<std::string> preset_names();

// Throws RequestError(INVALID_ARGUMENT) naming `field` for an unknown name.
std::string_view preset_yaml(std::string_view name, const std::string& field);

}  // namespace ipp::service
