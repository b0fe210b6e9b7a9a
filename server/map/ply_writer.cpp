#include "ply_writer.h"

#include <cstring>
#include <map>

namespace ipp::map {
namespace {

template <typename T>
void append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

struct PositionLess {
  bool operator()(const Eigen::Vector3f& a, const Eigen::Vector3f& b) const {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }
};

}  // namespace

std::string to_binary_ply(const Mesh& mesh) {
  std::map<Eigen::Vector3f, int32_t, PositionLess> index_of;
  std::vector<const Eigen::Vector3f*> unique;
  std::vector<int32_t> faces;
  faces.reserve(mesh.vertices.size());
  for (const auto& vertex : mesh.vertices) {
    const auto [it, added] = index_of.emplace(vertex, static_cast<int32_t>(unique.size()));
    if (added) unique.push_back(&it->first);
    faces.push_back(it->second);
  }
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment ipp TSDF mesh\nelement vertex " +
                    std::to_string(unique.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(mesh.triangle_count()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + unique.size() * 12 + mesh.triangle_count() * 13);
  for (const auto* vertex : unique) {
    append(out, vertex->x());
    append(out, vertex->y());
    append(out, vertex->z());
  }
  for (std::size_t i = 0; i + 2 < faces.size(); i += 3) {
    append(out, static_cast<uint8_t>(3));
    append(out, faces[i]);
    append(out, faces[i + 1]);
    append(out, faces[i + 2]);
  }
  return out;
}

}  // namespace ipp::map
