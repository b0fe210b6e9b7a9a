#include "text_file.h"

#include <fstream>
#include <sstream>

#include "connection.h"

namespace ipp::client {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CommandError("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace ipp::client
