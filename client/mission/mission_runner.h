#pragma once

#include <string>

#include "connection.h"
#include "mission_record.h"
#include "mission_spec.h"

namespace ipp::client {

struct MissionOptions {
  // Where every output goes (created if missing).
  std::string out_dir = "results/mission";
  // HOST:PORT of a running server; empty starts a local ipp-server.
  std::string server;
  ClientOptions client;
  // A progress line on stderr (rewritten in place on a terminal).
  bool progress = true;
};

// Flies `spec` in the MuJoCo world against the planner, as a real vehicle
// would: over gRPC only. Downloads the final mesh and OctoMap into the out
// directory and returns the record; a collision ends the mission early (the
// record says where and when), and so does a failure of the server or the
// world once the session exists (the record says why, and keeps what was
// flown and measured until then). So does a signal while an
// InterruptionGuard lives: the mission stops at its next step. Throws
// CommandError when the server or the world cannot be used at all.
MissionRecord run_mission(const MissionSpec& spec, const MissionOptions& options);

}  // namespace ipp::client
