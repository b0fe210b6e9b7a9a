#pragma once

#include <CLI/CLI.hpp>

#include "connection.h"

namespace ipp::client {

// `ipp map stats|query|mesh|octomap`: read a session's map back.
void add_map_commands(CLI::App& app, const ClientOptions& options);

}  // namespace ipp::client
