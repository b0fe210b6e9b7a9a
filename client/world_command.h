#pragma once

#include <CLI/CLI.hpp>

#include "connection.h"

namespace ipp::client {

// `ipp world check`: loads an MJCF world as missions do and reports what the
// simulator sees in it, before a mission is written for it.
void add_world_command(CLI::App& app, const ClientOptions& options);

}  // namespace ipp::client
