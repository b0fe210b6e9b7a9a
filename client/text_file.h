#pragma once

#include <string>

namespace ipp::client {

// The whole text of a file the user named; throws CommandError when it
// cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace ipp::client
