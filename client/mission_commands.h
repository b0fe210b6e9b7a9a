#pragma once

#include <CLI/CLI.hpp>

#include <vector>

#include "connection.h"

namespace ipp::client {

// `ipp mission run` and `ipp mission series`. `link_options` are those of
// the link to --server, which a mission without one warns it leaves out.
void add_mission_commands(CLI::App& app, const ClientOptions& options,
                          const std::vector<const CLI::Option*>& link_options);

}  // namespace ipp::client
