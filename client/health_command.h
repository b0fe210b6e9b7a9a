#pragma once

#include <CLI/CLI.hpp>

#include "connection.h"

namespace ipp::client {

// `ipp health [--service NAME]`: the server's grpc.health.v1 status; exits
// non-zero unless SERVING.
void add_health_command(CLI::App& app, const ClientOptions& options);

}  // namespace ipp::client
