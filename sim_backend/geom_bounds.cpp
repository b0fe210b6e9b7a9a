#include "geom_bounds.h"

#include <algorithm>

namespace ipp::sim {
namespace {

Eigen::AlignedBox3d symmetric(const Eigen::Vector3d& half) {
  return {-half, half};
}

// In the geom's own frame (not for meshes).
std::optional<Eigen::AlignedBox3d> local_bounds(const mjModel* m, int g) {
  const Eigen::Map<const Eigen::Vector3d> size(m->geom_size + 3 * g);
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE:
      return std::nullopt;
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID:
      return symmetric(size);
    case mjGEOM_SPHERE:
      return symmetric(Eigen::Vector3d::Constant(size.x()));
    case mjGEOM_CAPSULE:
      return symmetric({size.x(), size.x(), size.y() + size.x()});
    case mjGEOM_CYLINDER:
      return symmetric({size.x(), size.x(), size.y()});
    case mjGEOM_HFIELD: {
      const int field = m->geom_dataid[g];
      const double* field_size = m->hfield_size + 4 * field;
      const float* elevation = m->hfield_data + m->hfield_adr[field];
      const float highest =
          *std::max_element(elevation, elevation + m->hfield_nrow[field] * m->hfield_ncol[field]);
      return Eigen::AlignedBox3d(
          Eigen::Vector3d(-field_size[0], -field_size[1], -field_size[3]),
          Eigen::Vector3d(field_size[0], field_size[1], highest * field_size[2]));
    }
    default:
      return symmetric(Eigen::Vector3d::Constant(m->geom_rbound[g]));
  }
}

}  // namespace

std::optional<Eigen::AlignedBox3d> world_bounds(const mjModel* m, const mjData* d, int g) {
  // MuJoCo's rotation matrices are row-major.
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(d->geom_xmat +
                                                                                9 * g);
  const Eigen::Map<const Eigen::Vector3d> position(d->geom_xpos + 3 * g);
  if (m->geom_type[g] == mjGEOM_MESH) {
    // Each vertex into the world: a mesh's frame lies along its principal
    // axes, which a box round it in that frame would hold only loosely.
    const int mesh = m->geom_dataid[g];
    const Eigen::Map<const Eigen::Matrix3Xf> vertices(m->mesh_vert + 3 * m->mesh_vertadr[mesh], 3,
                                                      m->mesh_vertnum[mesh]);
    const Eigen::Matrix3Xd placed = (rotation * vertices.cast<double>()).colwise() + position;
    return Eigen::AlignedBox3d(placed.rowwise().minCoeff(), placed.rowwise().maxCoeff());
  }
  const std::optional<Eigen::AlignedBox3d> local = local_bounds(m, g);
  if (!local) return std::nullopt;
  const Eigen::Vector3d centre = position + rotation * local->center();
  const Eigen::Vector3d half = rotation.cwiseAbs() * (local->sizes() / 2);
  return Eigen::AlignedBox3d(centre - half, centre + half);
}

}  // namespace ipp::sim
