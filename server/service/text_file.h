#pragma once

#include <optional>
#include <string>

namespace ipp::service {

// The whole text of a settings file, or nothing when it cannot be read (the
// caller says which setting named it).
std::optional<std::string> read_text_file(const std::string& path);

}  // namespace ipp::service
