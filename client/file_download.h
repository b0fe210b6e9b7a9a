#pragma once

#include <string>

#include "call_interruption.h"
#include "connection.h"
#include "ipp/v1/mapping.pb.h"
#include "result_file.h"

namespace ipp::client {

// Writes a streamed file (GetMesh, GetOccupancyMap) to `path`; returns its
// size. The file appears whole or not at all: a stream cut short, by the
// server or by `interruption`, leaves nothing that could pass for the file.
template <typename Reader>
std::size_t save_stream(Reader& reader, const std::string& path, const std::string& rpc,
                        const CallInterruption& interruption) {
  ResultFile file(path, /*binary=*/true);
  std::size_t size = 0;
  ipp::v1::FileChunk chunk;
  while (reader.Read(&chunk)) {
    file.stream().write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    size += chunk.data().size();
  }
  const grpc::Status status = reader.Finish();
  if (const char* signal_name = interruption.cancelled_by(); signal_name && !status.ok()) {
    throw CommandError(std::string("interrupted by ") + signal_name + "; " + path +
                       " was not written");
  }
  if (status.error_code() == grpc::StatusCode::CANCELLED) {
    // Not interrupted, so the server cancelled it.
    throw RpcError(RpcError(rpc, status),
                   " (the server cancels an export when a piece of it takes longer than its "
                   "limits.export_stall_s to get through, the link being too slow or stalled, "
                   "or when it shuts down with the export under way)");
  }
  check_status(status, rpc);
  file.commit();
  return size;
}

}  // namespace ipp::client
