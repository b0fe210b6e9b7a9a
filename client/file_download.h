#pragma once

#include <fstream>
#include <string>

#include "connection.h"
#include "ipp/v1/mapping.pb.h"

namespace ipp::client {

// Writes a streamed file (GetMesh, GetOccupancyMap) to `path`; returns its
// size.
template <typename Reader>
std::size_t save_stream(Reader& reader, const std::string& path, const std::string& rpc) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw CommandError("cannot write " + path);
  ipp::v1::FileChunk chunk;
  std::size_t size = 0;
  while (reader.Read(&chunk)) {
    out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    size += chunk.data().size();
  }
  check_status(reader.Finish(), rpc);
  if (!out) throw CommandError("writing " + path + " failed");
  return size;
}

}  // namespace ipp::client
