#pragma once

#include <CLI/CLI.hpp>

#include "connection.h"

namespace ipp::client {

// `ipp mission run` and `ipp mission series`.
void add_mission_commands(CLI::App& app, const ClientOptions& options);

}  // namespace ipp::client
