#include "ground_truth.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "random_vector.h"
#include "seed_streams.h"

namespace ipp::sim {
namespace {

struct GeomFrame {
  Eigen::Vector3d position;
  Eigen::Matrix3d rotation;  // geom to world
  Eigen::Vector3d size;
};

GeomFrame frame_of(const mjModel* m, const mjData* d, int g) {
  GeomFrame f;
  f.position = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * g);
  f.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * g);
  f.size = Eigen::Map<const Eigen::Vector3d>(m->geom_size + 3 * g);
  return f;
}

bool is_world_geom(const MujocoWorld& world, int g) {
  return world.model()->geom_group[g] != kVehicleGeomGroup;
}

// Corner `k` (0-2) of face `face` of a mesh, in its geom's frame.
Eigen::Vector3d mesh_corner(const mjModel* m, int mesh, int face, int k) {
  const int vertex = m->mesh_face[3 * (m->mesh_faceadr[mesh] + face) + k];
  return Eigen::Map<const Eigen::Vector3f>(m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + vertex))
      .cast<double>();
}

// Whether a ray from `p` along a fixed oblique direction (no axis or
// diagonal, which grid-aligned points and faces would meet edge-on) crosses
// the mesh's triangles an odd number of times: inside, for a closed mesh.
bool inside_mesh(const mjModel* m, int mesh, const Eigen::Vector3d& p) {
  const Eigen::Vector3d direction = Eigen::Vector3d(0.5377, 0.3171, 0.7815).normalized();
  bool inside = false;
  for (int t = 0; t < m->mesh_facenum[mesh]; ++t) {
    // Moller-Trumbore.
    const Eigen::Vector3d a = mesh_corner(m, mesh, t, 0);
    const Eigen::Vector3d ab = mesh_corner(m, mesh, t, 1) - a;
    const Eigen::Vector3d ac = mesh_corner(m, mesh, t, 2) - a;
    const Eigen::Vector3d h = direction.cross(ac);
    const double det = ab.dot(h);
    if (std::abs(det) < 1e-12) continue;
    const Eigen::Vector3d ap = p - a;
    const double u = ap.dot(h) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = ap.cross(ab);
    const double v = direction.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    if (ac.dot(q) / det > 0.0) inside = !inside;
  }
  return inside;
}

// A height field's elevation at (x, y) in its geom's frame (within its
// extent), on the triangles MuJoCo draws and casts rays against: each cell
// of the grid is cut along its diagonal from (column, row) to (column + 1,
// row + 1). Columns run along x, rows along y, each from -size to +size.
double height_field_elevation(const mjModel* m, int field, double x, double y) {
  const double* size = m->hfield_size + 4 * field;
  const int rows = m->hfield_nrow[field];
  const int columns = m->hfield_ncol[field];
  const float* elevation = m->hfield_data + m->hfield_adr[field];
  const double column = std::clamp((x + size[0]) / (2.0 * size[0]), 0.0, 1.0) * (columns - 1);
  const double row = std::clamp((y + size[1]) / (2.0 * size[1]), 0.0, 1.0) * (rows - 1);
  const int c = std::min(static_cast<int>(column), columns - 2);
  const int r = std::min(static_cast<int>(row), rows - 2);
  const double fc = column - c;
  const double fr = row - r;
  const auto at = [&](int rr, int cc) { return static_cast<double>(elevation[rr * columns + cc]); };
  const double height =
      fc >= fr ? at(r, c) + fc * (at(r, c + 1) - at(r, c)) + fr * (at(r + 1, c + 1) - at(r, c + 1))
               : at(r, c) + fr * (at(r + 1, c) - at(r, c)) + fc * (at(r + 1, c + 1) - at(r + 1, c));
  return height * size[2];
}

// Below a height field's surface and above its base.
bool inside_height_field(const mjModel* m, int field, const Eigen::Vector3d& p) {
  const double* size = m->hfield_size + 4 * field;
  if (std::abs(p.x()) > size[0] || std::abs(p.y()) > size[1] || p.z() < -size[3]) return false;
  return p.z() < height_field_elevation(m, field, p.x(), p.y());
}

// Local-frame inside tests, `margin` deep (for meshes and height fields:
// the corners of a cube `margin` round the point inside).
bool inside_local(const mjModel* m, int g, const Eigen::Vector3d& p, double margin) {
  const Eigen::Vector3d s = Eigen::Map<const Eigen::Vector3d>(m->geom_size + 3 * g);
  const auto inside_around = [&](auto&& inside) {
    if (margin <= 0.0) return inside(p);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d offset((corner & 1) ? margin : -margin, (corner & 2) ? margin : -margin,
                                   (corner & 4) ? margin : -margin);
      if (!inside(Eigen::Vector3d(p + offset))) return false;
    }
    return true;
  };
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE:
      return p.z() < -margin;
    case mjGEOM_BOX:
      return (p.cwiseAbs().array() < (s.array() - margin)).all();
    case mjGEOM_SPHERE:
      return p.norm() < s.x() - margin;
    case mjGEOM_CAPSULE: {
      const double z = std::clamp(p.z(), -s.y(), s.y());
      return (p - Eigen::Vector3d(0, 0, z)).norm() < s.x() - margin;
    }
    case mjGEOM_CYLINDER:
      return p.head<2>().norm() < s.x() - margin && std::abs(p.z()) < s.y() - margin;
    case mjGEOM_ELLIPSOID:
      return p.cwiseQuotient(s).norm() < 1.0 - margin / s.minCoeff();
    case mjGEOM_MESH:
      // Most points lie beyond its bounding sphere, which its faces need not see.
      if (p.norm() > m->geom_rbound[g]) return false;
      return inside_around(
          [&](const Eigen::Vector3d& q) { return inside_mesh(m, m->geom_dataid[g], q); });
    case mjGEOM_HFIELD:
      return inside_around(
          [&](const Eigen::Vector3d& q) { return inside_height_field(m, m->geom_dataid[g], q); });
    default:
      return false;
  }
}

struct SurfacePoint {
  Eigen::Vector3d position;
  Eigen::Vector3d outward;  // unit
};

class SurfaceSampler {
 public:
  SurfaceSampler(const Region& target, const GroundTruthSpacing& spacing, uint64_t seed)
      : target_(target),
        spacing_(spacing.surface_m),
        max_draws_(spacing.max_surface_draws),
        rng_(seed) {}

  // Points on a patch of `area`, drawn by `draw` in geom coordinates (it
  // returns a Vector3d, not an Eigen expression that would outlive its
  // operands), with the surface's outward direction there from `normal`.
  template <typename Draw, typename Normal>
  void patch(double area, const GeomFrame& f, Draw&& draw, Normal&& normal,
             std::vector<SurfacePoint>& out) {
    const double expected = area / (spacing_ * spacing_);
    expected_draws_ += expected;
    if (!(expected_draws_ <= max_draws_)) {
      std::ostringstream message;
      message << "the world's surfaces need more than " << max_draws_ << " points at " << spacing_
              << " m apart (drawn over each geom's whole surface); sample them more "
              << "coarsely";
      throw std::runtime_error(message.str());
    }
    std::poisson_distribution<long> count(std::max(expected, 1e-9));
    for (long i = count(rng_); i > 0; --i) {
      const Eigen::Vector3d local = draw();
      const Eigen::Vector3d p = f.position + f.rotation * local;
      if (target_.contains(p)) out.push_back({p, f.rotation * normal(local)});
    }
  }

  double uniform(double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(rng_);
  }
  Eigen::Vector3d direction() {
    std::normal_distribution<double> n;
    return random_vector(n, rng_).normalized();
  }

  const Region& target() const { return target_; }

 private:
  Region target_;
  double spacing_;
  double max_draws_;
  double expected_draws_ = 0.0;
  std::mt19937_64 rng_;
};

// Points on the triangle (a, b, c) of a geom's frame, whose outward
// direction is `outward`.
void sample_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& outward, const GeomFrame& f, SurfaceSampler& s,
                     std::vector<SurfacePoint>& out) {
  s.patch(
      0.5 * (b - a).cross(c - a).norm(), f,
      [&]() -> Eigen::Vector3d {
        double u = s.uniform(0, 1);
        double v = s.uniform(0, 1);
        if (u + v > 1) {
          u = 1 - u;
          v = 1 - v;
        }
        return Eigen::Vector3d(a + u * (b - a) + v * (c - a));
      },
      [&](const Eigen::Vector3d&) { return outward; }, out);
}

// A height field's surface as MuJoCo draws it: the triangles of its grid
// (height_field_elevation), the four sides down to its base and the base.
void sample_height_field(const mjModel* m, int field, const GeomFrame& f, SurfaceSampler& s,
                         std::vector<SurfacePoint>& out) {
  const double* size = m->hfield_size + 4 * field;
  const int rows = m->hfield_nrow[field];
  const int columns = m->hfield_ncol[field];
  const float* elevation = m->hfield_data + m->hfield_adr[field];
  const auto point = [&](int r, int c) {
    return Eigen::Vector3d(size[0] * (2.0 * c / (columns - 1) - 1.0),
                           size[1] * (2.0 * r / (rows - 1) - 1.0),
                           elevation[r * columns + c] * size[2]);
  };
  const auto upward = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
    const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
    return Eigen::Vector3d(normal.z() < 0 ? -normal : normal);
  };
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < columns; ++c) {
      const Eigen::Vector3d low = point(r, c);
      const Eigen::Vector3d high = point(r + 1, c + 1);
      for (const Eigen::Vector3d& third : {point(r, c + 1), point(r + 1, c)}) {
        sample_triangle(low, high, third, upward(low, high, third), f, s, out);
      }
    }
  }
  // A side between two neighbouring grid points of the border, as two
  // triangles from their elevations down to the base.
  const auto side = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& outward) {
    const Eigen::Vector3d p_base(p.x(), p.y(), -size[3]);
    const Eigen::Vector3d q_base(q.x(), q.y(), -size[3]);
    sample_triangle(p_base, q_base, q, outward, f, s, out);
    sample_triangle(p_base, q, p, outward, f, s, out);
  };
  for (int r = 0; r + 1 < rows; ++r) {
    side(point(r, 0), point(r + 1, 0), -Eigen::Vector3d::UnitX());
    side(point(r, columns - 1), point(r + 1, columns - 1), Eigen::Vector3d::UnitX());
  }
  for (int c = 0; c + 1 < columns; ++c) {
    side(point(0, c), point(0, c + 1), -Eigen::Vector3d::UnitY());
    side(point(rows - 1, c), point(rows - 1, c + 1), Eigen::Vector3d::UnitY());
  }
  const Eigen::Vector3d corner(size[0], size[1], -size[3]);
  const Eigen::Vector3d across(-size[0], -size[1], -size[3]);
  for (const Eigen::Vector3d& third : {Eigen::Vector3d(size[0], -size[1], -size[3]),
                                       Eigen::Vector3d(-size[0], size[1], -size[3])}) {
    sample_triangle(corner, across, third, -Eigen::Vector3d::UnitZ(), f, s, out);
  }
}

void sample_geom(const mjModel* m, const mjData* d, int g, SurfaceSampler& s,
                 std::vector<SurfacePoint>& out) {
  const GeomFrame f = frame_of(m, d, g);
  const Eigen::Vector3d& z = f.size;
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE: {
      // Infinite planes (size 0) are cut to the target's extent.
      const double reach = (s.target().max - s.target().min).norm();
      const double hx = z.x() > 0 ? z.x() : reach;
      const double hy = z.y() > 0 ? z.y() : reach;
      const Eigen::Vector3d centre_local =
          f.rotation.transpose() * ((s.target().min + s.target().max) / 2 - f.position);
      const double cx = z.x() > 0 ? 0.0 : centre_local.x();
      const double cy = z.y() > 0 ? 0.0 : centre_local.y();
      s.patch(
          4 * hx * hy, f,
          [&]() -> Eigen::Vector3d {
            // y first, as random_vector draws.
            const double y = cy + s.uniform(-hy, hy);
            const double x = cx + s.uniform(-hx, hx);
            return {x, y, 0.0};
          },
          [](const Eigen::Vector3d&) { return Eigen::Vector3d::UnitZ(); }, out);
      break;
    }
    case mjGEOM_BOX:
      for (int axis = 0; axis < 3; ++axis) {
        const int a = (axis + 1) % 3;
        const int b = (axis + 2) % 3;
        for (const double side : {-1.0, 1.0}) {
          s.patch(
              4 * z[a] * z[b], f,
              [&]() -> Eigen::Vector3d {
                Eigen::Vector3d p;
                p[axis] = side * z[axis];
                p[a] = s.uniform(-z[a], z[a]);
                p[b] = s.uniform(-z[b], z[b]);
                return p;
              },
              [&](const Eigen::Vector3d&) {
                return Eigen::Vector3d(side * Eigen::Vector3d::Unit(axis));
              },
              out);
        }
      }
      break;
    case mjGEOM_SPHERE:
      s.patch(
          4 * std::numbers::pi * z.x() * z.x(), f,
          [&]() -> Eigen::Vector3d { return z.x() * s.direction(); },
          [](const Eigen::Vector3d& p) { return p.normalized(); }, out);
      break;
    case mjGEOM_ELLIPSOID: {
      // Knud Thomsen's approximation of the area. Points by scaling a
      // sphere's, kept in proportion to the area the scaling gives each
      // (|(b c u_x, a c u_y, a b u_z)| for direction u), so that they are as
      // dense all over: scaled alone, they crowd the ends of the long axes.
      const Eigen::Vector3d stretch(z.y() * z.z(), z.x() * z.z(), z.x() * z.y());
      const double most = stretch.maxCoeff();
      s.patch(
          4 * std::numbers::pi *
              std::pow((std::pow(z.x() * z.y(), 1.6) + std::pow(z.x() * z.z(), 1.6) +
                        std::pow(z.y() * z.z(), 1.6)) /
                           3.0,
                       1.0 / 1.6),
          f,
          [&]() -> Eigen::Vector3d {
            for (;;) {
              const Eigen::Vector3d u = s.direction();
              if (s.uniform(0, most) <= u.cwiseProduct(stretch).norm()) return u.cwiseProduct(z);
            }
          },
          [&](const Eigen::Vector3d& p) {
            return Eigen::Vector3d(p.cwiseQuotient(z.cwiseProduct(z)).normalized());
          },
          out);
      break;
    }
    case mjGEOM_CAPSULE:
    case mjGEOM_CYLINDER: {
      const double r = z.x();
      const double h = z.y();
      s.patch(
          2 * std::numbers::pi * r * 2 * h, f,
          [&]() -> Eigen::Vector3d {
            const double angle = s.uniform(0, 2 * std::numbers::pi);
            return Eigen::Vector3d(r * std::cos(angle), r * std::sin(angle), s.uniform(-h, h));
          },
          [](const Eigen::Vector3d& p) { return Eigen::Vector3d(p.x(), p.y(), 0.0).normalized(); },
          out);
      for (const double side : {-1.0, 1.0}) {
        if (m->geom_type[g] == mjGEOM_CAPSULE) {
          s.patch(
              2 * std::numbers::pi * r * r, f,
              [&]() -> Eigen::Vector3d {
                Eigen::Vector3d dir = s.direction();
                dir.z() = side * std::abs(dir.z());
                return Eigen::Vector3d(r * dir + Eigen::Vector3d(0, 0, side * h));
              },
              [&](const Eigen::Vector3d& p) {
                return Eigen::Vector3d((p - Eigen::Vector3d(0, 0, side * h)).normalized());
              },
              out);
        } else {
          s.patch(
              std::numbers::pi * r * r, f,
              [&]() -> Eigen::Vector3d {
                const double radius = r * std::sqrt(s.uniform(0, 1));
                const double angle = s.uniform(0, 2 * std::numbers::pi);
                return Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle),
                                       side * h);
              },
              [&](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, side); }, out);
        }
      }
      break;
    }
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[g];
      for (int t = 0; t < m->mesh_facenum[mesh]; ++t) {
        const Eigen::Vector3d a = mesh_corner(m, mesh, t, 0);
        const Eigen::Vector3d b = mesh_corner(m, mesh, t, 1);
        const Eigen::Vector3d c = mesh_corner(m, mesh, t, 2);
        // MuJoCo keeps mesh faces wound counter-clockwise seen from outside.
        sample_triangle(a, b, c, (b - a).cross(c - a).normalized(), f, s, out);
      }
      break;
    }
    case mjGEOM_HFIELD:
      sample_height_field(m, m->geom_dataid[g], f, s, out);
      break;
    default:
      break;
  }
}

}  // namespace

bool inside_any_geom(const MujocoWorld& world, const Eigen::Vector3d& point, double margin_m) {
  const mjModel* m = world.model();
  const mjData* d = world.data();
  for (int g = 0; g < m->ngeom; ++g) {
    if (!is_world_geom(world, g)) continue;
    const GeomFrame f = frame_of(m, d, g);
    if (inside_local(m, g, f.rotation.transpose() * (point - f.position), margin_m)) {
      return true;
    }
  }
  return false;
}

GroundTruth sample_ground_truth(const MujocoWorld& world, const Region& target,
                                const GroundTruthSpacing& spacing, uint64_t seed) {
  GroundTruth truth;
  SurfaceSampler sampler(target, spacing, seed_of(seed, RandomSource::kSurfaceSamples));
  std::vector<SurfacePoint> candidates;
  for (int g = 0; g < world.model()->ngeom; ++g) {
    if (is_world_geom(world, g)) sample_geom(world.model(), world.data(), g, sampler, candidates);
  }
  // Surfaces buried in another geom cannot be seen, nor those pressed
  // against one (a building's footprint on the ground, the back of a
  // pilaster on its facade): there, just outside the surface is inside
  // another geom. A flush face shared by two geoms side by side stays: the
  // margin keeps its points, and free space lies in front of them.
  constexpr double kInFrontM = 1e-3;
  for (const auto& [p, outward] : candidates) {
    if (!inside_any_geom(world, p, 1e-6) && !inside_any_geom(world, p + kInFrontM * outward)) {
      truth.surface_points.push_back(p);
    }
  }
  // Free space on a jittered grid.
  std::mt19937_64 rng(seed_of(seed, RandomSource::kVolumeSamples));
  const double step = spacing.volume_m;
  std::uniform_real_distribution<double> jitter(0.0, step);
  for (double x = target.min.x(); x < target.max.x(); x += step) {
    for (double y = target.min.y(); y < target.max.y(); y += step) {
      for (double z = target.min.z(); z < target.max.z(); z += step) {
        const Eigen::Vector3d p = Eigen::Vector3d(x, y, z) + random_vector(jitter, rng);
        if (target.contains(p) && !inside_any_geom(world, p)) truth.free_points.push_back(p);
      }
    }
  }
  return truth;
}

}  // namespace ipp::sim
