#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "map/depth_frame.h"

namespace ipp::testing {

// A solid whose surface can be ray cast and measured exactly.
class Shape {
 public:
  virtual ~Shape() = default;
  // Smallest t > 0 with origin + t * direction on the surface.
  virtual std::optional<double> intersect(const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& direction) const = 0;
  // Unsigned distance to the surface.
  virtual double surface_distance(const Eigen::Vector3d& point) const = 0;
  virtual bool contains(const Eigen::Vector3d& point) const = 0;
  // A point uniformly spread over the surface.
  virtual Eigen::Vector3d sample_surface(std::mt19937& rng) const = 0;
};

std::unique_ptr<Shape> make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max);
std::unique_ptr<Shape> make_sphere(const Eigen::Vector3d& centre, double radius);
// The half-space below the plane z = height (a floor).
std::unique_ptr<Shape> make_floor(double height);

// Shapes, a camera and exact depth images of them.
class AnalyticScene {
 public:
  void add(std::unique_ptr<Shape> shape) { shapes_.push_back(std::move(shape)); }

  std::optional<double> ray_length(const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction) const;
  double surface_distance(const Eigen::Vector3d& point) const;
  bool inside_solid(const Eigen::Vector3d& point) const;
  std::vector<Eigen::Vector3d> sample_surfaces(std::size_t count, unsigned seed) const;
  // Whether the camera sees `point` (in its frustum and range, nothing in
  // between).
  bool visible(const Eigen::Vector3d& point, const map::PinholeCamera& camera,
               const Eigen::Isometry3d& world_from_camera) const;
  // Surface points that at least one of the poses sees.
  std::vector<Eigen::Vector3d> sample_visible_surfaces(
      std::size_t count, unsigned seed, const map::PinholeCamera& camera,
      const std::vector<Eigen::Isometry3d>& poses) const;

  // Planar depth through each pixel centre; pixels that hit nothing within
  // max range get +inf.
  map::DepthFrame render(const map::PinholeCamera& camera,
                         const Eigen::Isometry3d& world_from_camera) const;

 private:
  std::vector<std::unique_ptr<Shape>> shapes_;
};

// The paper's camera at a reduced resolution: 90 x 73.7 degrees, 5 m.
map::PinholeCamera test_camera(int width = 160, int height = 120);

// Camera pose at `position` looking along `forward` (world z up).
Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target);

// A 10 x 10 x 3 m room with a floor, four walls, a box and a sphere; camera
// positions inside it look around.
AnalyticScene room_scene();
std::vector<Eigen::Isometry3d> room_viewpoints(int count);

}  // namespace ipp::testing
