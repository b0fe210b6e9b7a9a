#include "result_file.h"

#include <cerrno>
#include <cstring>
#include <string>

#include "connection.h"

namespace ipp::client {

namespace {

// The folders a result goes into are made as `mkdir -p` would: an operator's
// `--out results/mesh.ply` in a fresh checkout names one not yet there.
const std::filesystem::path& with_folders(const std::filesystem::path& partial) {
  const std::filesystem::path folder = partial.parent_path();
  std::error_code failed;
  if (!folder.empty()) std::filesystem::create_directories(folder, failed);
  if (failed) {
    throw CommandError("cannot make the folder " + folder.string() + " for " + partial.string() +
                       ": " + failed.message());
  }
  return partial;
}

}  // namespace

ResultFile::ResultFile(std::filesystem::path path, bool binary)
    : path_(std::move(path)),
      partial_(path_.string() + ".part"),
      out_(with_folders(partial_), binary ? std::ios::binary | std::ios::out : std::ios::out) {
  if (!out_) {
    throw CommandError("cannot write " + partial_.string() + ": " + std::strerror(errno));
  }
}

ResultFile::~ResultFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(partial_, ignored);
}

void ResultFile::commit() {
  out_.close();
  // errno as the failed write or close left it: ofstream keeps no reason.
  if (!out_) {
    throw CommandError("writing " + partial_.string() + " failed: " + std::strerror(errno));
  }
  std::error_code renamed;
  std::filesystem::rename(partial_, path_, renamed);
  if (renamed) {
    throw CommandError("cannot put " + partial_.string() + " in place: " + renamed.message());
  }
  committed_ = true;
}

}  // namespace ipp::client
