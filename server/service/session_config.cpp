#include "session_config.h"

#include "config_conversion.h"
#include "presets.h"
#include "yaml_message.h"

namespace ipp::service {
namespace {

// Validates one layer on its own, so that an error names the request field
// that carried the bad value, then lays it over `config`.
void apply_layer(const ipp::v1::SessionConfig& layer, const std::string& path,
                 ipp::v1::SessionConfig& config) {
  validate_map_config(layer.map(), path + ".map");
  validate_planner_config(layer.planner(), path + ".planner");
  config.MergeFrom(layer);
}

ipp::v1::SessionConfig yaml_layer(const std::string& text, const std::string& path) {
  ipp::v1::SessionConfig layer;
  merge_yaml_into_message(parse_yaml_text(text, path), layer, path);
  return layer;
}

}  // namespace

ipp::v1::SessionConfig resolve_session_config(const std::string& preset,
                                              const std::string& overrides_yaml,
                                              const ipp::v1::SessionConfig& overrides) {
  ipp::v1::SessionConfig config;
  *config.mutable_map() = to_proto(map::MapConfig{});
  *config.mutable_planner() = to_proto(planning::PlannerConfig{});

  const std::string preset_name = preset.empty() ? std::string(kDefaultPreset) : preset;
  apply_layer(yaml_layer(std::string(preset_yaml(preset_name, "preset")), "preset"), "preset",
              config);
  if (!overrides_yaml.empty()) {
    apply_layer(yaml_layer(overrides_yaml, "config_yaml"), "config_yaml", config);
  }
  apply_layer(overrides, "config", config);
  return config;
}

}  // namespace ipp::service
