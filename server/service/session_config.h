#pragma once

#include <string>

#include "ipp/v1/config.pb.h"

namespace ipp::service {

// Resolves a session's configuration: the paper's defaults, then the preset
// (empty means kDefaultPreset), then `overrides_yaml`, then the fields set in
// `overrides`. The result has every field set and is validated; errors throw
// RequestError(INVALID_ARGUMENT) naming the request field.
ipp::v1::SessionConfig resolve_session_config(const std::string& preset,
                                              const std::string& overrides_yaml,
                                              const ipp::v1::SessionConfig& overrides);

}  // namespace ipp::service
