#include "text_file.h"

#include <fstream>
#include <sstream>

namespace ipp::service {

std::optional<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace ipp::service
