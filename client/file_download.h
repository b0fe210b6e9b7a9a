#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <optional>
#include <string>

#include "call_interruption.h"
#include "calls/stall_watchdog.h"
#include "connection.h"
#include "ipp/v1/mapping.pb.h"
#include "result_file.h"

namespace ipp::client {

// Writes a streamed file (GetMesh, GetOccupancyMap) to `path`; returns its
// size. The file appears whole or not at all: a stream cut short, by the
// server or by `interruption`, leaves nothing that could pass for the file;
// nor does one that ends well short of the size its chunks give, or with a
// chunk out of place (something between ending the stream early).
// `stall` cancels the call when no chunk comes for its limit (--timeout-s):
// a download has no deadline as a whole, which a large file on a slow link
// would outlast while it made progress.
template <typename Reader>
std::size_t save_stream(Reader& reader, const std::string& path, const std::string& rpc,
                        const CallInterruption& interruption, proto::StallWatchdog& stall) {
  ResultFile file(path, /*binary=*/true);
  std::size_t size = 0;
  std::optional<uint64_t> total;
  bool in_place = true;
  ipp::v1::FileChunk chunk;
  while (reader.Read(&chunk)) {
    in_place = in_place && chunk.offset() == size &&
               total.value_or(chunk.total_bytes()) == chunk.total_bytes();
    total = chunk.total_bytes();
    file.stream().write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    size += chunk.data().size();
    stall.progressed();
  }
  const grpc::Status status = reader.Finish();
  if (const char* signal_name = interruption.cancelled_by(); signal_name && !status.ok()) {
    throw CommandError(std::string("interrupted by ") + signal_name + "; " + path +
                       " was not written");
  }
  if (stall.fired() && !status.ok()) {
    throw RpcError(RpcError(rpc, status),
                   fmt::format(" (nothing of it came for {:g} s, --timeout-s, after {} bytes: the "
                               "link is stalled, or too slow for a piece of the file in that "
                               "time; a longer --timeout-s waits longer)",
                               stall.limit().count(), size));
  }
  if (status.error_code() == grpc::StatusCode::CANCELLED) {
    // Not interrupted, so the server cancelled it.
    throw RpcError(RpcError(rpc, status),
                   " (the server cancels an export when a piece of it takes longer than its "
                   "limits.export_stall_s to get through, the link being too slow or stalled, "
                   "or when it shuts down with the export under way)");
  }
  check_status(status, rpc);
  if (!in_place || !total || *total != size) {
    throw CommandError(rpc + " ended at " + std::to_string(size) + " bytes of " +
                       (total ? std::to_string(*total) : std::string("an unknown size")) +
                       (in_place ? "" : ", with a piece out of place") + "; " + path +
                       " was not written");
  }
  file.commit();
  return size;
}

}  // namespace ipp::client
