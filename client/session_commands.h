#pragma once

#include <CLI/CLI.hpp>

#include "connection.h"

namespace ipp::client {

// `ipp session create|get|list|delete`.
void add_session_commands(CLI::App& app, const ClientOptions& options);

}  // namespace ipp::client
