#include "presets.h"

#include <string>
#include <utility>

#include "request_error.h"

namespace ipp::service {

// Defined by the source CMake generates from presets/*.yaml.
const std::vector<std::pair<std::string_view, std::string_view>>& embedded_presets();

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : embedded_presets()) names.emplace_back(name);
  return names;
}

std::string_view preset_yaml(std::string_view name, const std::string& field) {
  for (const auto& [preset, text] : embedded_presets()) {
    if (preset == name) return text;
  }
  std::string known;
  for (const auto& preset : preset_names()) known += (known.empty() ? "" : ", ") + preset;
  throw_invalid_field(field, "unknown preset '" + std::string(name) + "'; known: " + known);
}

}  // namespace ipp::service
