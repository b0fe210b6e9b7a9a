#include "support/analytic_scene.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace ipp::testing {
namespace {

class Box final : public Shape {
 public:
  Box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) : min_(min), max_(max) {}

  std::optional<double> intersect(const Eigen::Vector3d& origin,
                                  const Eigen::Vector3d& direction) const override {
    double t_near = -std::numeric_limits<double>::infinity();
    double t_far = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(direction[axis]) < 1e-12) {
        if (origin[axis] < min_[axis] || origin[axis] > max_[axis]) return std::nullopt;
        continue;
      }
      double t0 = (min_[axis] - origin[axis]) / direction[axis];
      double t1 = (max_[axis] - origin[axis]) / direction[axis];
      if (t0 > t1) std::swap(t0, t1);
      t_near = std::max(t_near, t0);
      t_far = std::min(t_far, t1);
    }
    if (t_near > t_far || t_far <= 0.0) return std::nullopt;
    return t_near > 0.0 ? t_near : t_far;
  }

  double surface_distance(const Eigen::Vector3d& p) const override {
    const Eigen::Vector3d outside = (min_ - p).cwiseMax(p - max_).cwiseMax(Eigen::Vector3d::Zero());
    if (outside.squaredNorm() > 0.0) return outside.norm();
    const Eigen::Vector3d inside = (p - min_).cwiseMin(max_ - p);
    return inside.minCoeff();
  }

  bool contains(const Eigen::Vector3d& p) const override {
    return (p.array() >= min_.array()).all() && (p.array() <= max_.array()).all();
  }

  Eigen::Vector3d sample_surface(std::mt19937& rng) const override {
    const Eigen::Vector3d size = max_ - min_;
    const std::array<double, 3> face_area = {size.y() * size.z(), size.x() * size.z(),
                                             size.x() * size.y()};
    std::discrete_distribution<int> pick_axis(face_area.begin(), face_area.end());
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int axis = pick_axis(rng);
    Eigen::Vector3d p = min_ + size.cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    p[axis] = unit(rng) < 0.5 ? min_[axis] : max_[axis];
    return p;
  }

 private:
  Eigen::Vector3d min_;
  Eigen::Vector3d max_;
};

class Sphere final : public Shape {
 public:
  Sphere(const Eigen::Vector3d& centre, double radius) : centre_(centre), radius_(radius) {}

  std::optional<double> intersect(const Eigen::Vector3d& origin,
                                  const Eigen::Vector3d& direction) const override {
    const Eigen::Vector3d oc = origin - centre_;
    const double a = direction.squaredNorm();
    const double b = 2.0 * oc.dot(direction);
    const double c = oc.squaredNorm() - radius_ * radius_;
    const double discriminant = b * b - 4 * a * c;
    if (discriminant < 0) return std::nullopt;
    const double root = std::sqrt(discriminant);
    const double t0 = (-b - root) / (2 * a);
    const double t1 = (-b + root) / (2 * a);
    if (t0 > 0) return t0;
    if (t1 > 0) return t1;
    return std::nullopt;
  }

  double surface_distance(const Eigen::Vector3d& p) const override {
    return std::abs((p - centre_).norm() - radius_);
  }

  bool contains(const Eigen::Vector3d& p) const override { return (p - centre_).norm() <= radius_; }

  Eigen::Vector3d sample_surface(std::mt19937& rng) const override {
    std::normal_distribution<double> normal;
    const Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
    return centre_ + radius_ * direction.normalized();
  }

 private:
  Eigen::Vector3d centre_;
  double radius_;
};

}  // namespace

std::unique_ptr<Shape> make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  return std::make_unique<Box>(min, max);
}

std::unique_ptr<Shape> make_sphere(const Eigen::Vector3d& centre, double radius) {
  return std::make_unique<Sphere>(centre, radius);
}

std::unique_ptr<Shape> make_floor(double height) {
  // A thick slab stands in for the half-space; its sampled surface is the top.
  return make_box(Eigen::Vector3d(-50, -50, height - 1.0), Eigen::Vector3d(50, 50, height));
}

std::optional<double> AnalyticScene::ray_length(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& direction) const {
  std::optional<double> best;
  for (const auto& shape : shapes_) {
    const auto t = shape->intersect(origin, direction);
    if (t && (!best || *t < *best)) best = t;
  }
  return best;
}

double AnalyticScene::surface_distance(const Eigen::Vector3d& point) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& shape : shapes_) best = std::min(best, shape->surface_distance(point));
  return best;
}

bool AnalyticScene::inside_solid(const Eigen::Vector3d& point) const {
  for (const auto& shape : shapes_) {
    if (shape->contains(point)) return true;
  }
  return false;
}

std::vector<Eigen::Vector3d> AnalyticScene::sample_surfaces(std::size_t count,
                                                            unsigned seed) const {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, shapes_.size() - 1);
  std::vector<Eigen::Vector3d> points;
  while (points.size() < count) {
    const Eigen::Vector3d p = shapes_[pick(rng)]->sample_surface(rng);
    // Keep only points on the outer surface of the union.
    bool buried = false;
    for (const auto& shape : shapes_) {
      if (shape->contains(p) && shape->surface_distance(p) > 1e-9) buried = true;
    }
    if (!buried) points.push_back(p);
  }
  return points;
}

bool AnalyticScene::visible(const Eigen::Vector3d& point, const map::PinholeCamera& camera,
                            const Eigen::Isometry3d& world_from_camera) const {
  const Eigen::Vector3d p = world_from_camera.inverse() * point;
  if (p.z() < camera.min_range_m || p.z() > camera.max_range_m) return false;
  const double u = camera.fx * p.x() / p.z() + camera.cx;
  const double v = camera.fy * p.y() / p.z() + camera.cy;
  if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) return false;
  const Eigen::Vector3d origin = world_from_camera.translation();
  const Eigen::Vector3d direction = (point - origin).normalized();
  const auto hit = ray_length(origin, direction);
  return hit && *hit >= (point - origin).norm() - 1e-6;
}

std::vector<Eigen::Vector3d> AnalyticScene::sample_visible_surfaces(
    std::size_t count, unsigned seed, const map::PinholeCamera& camera,
    const std::vector<Eigen::Isometry3d>& poses) const {
  std::vector<Eigen::Vector3d> out;
  for (const auto& point : sample_surfaces(count, seed)) {
    for (const auto& pose : poses) {
      if (visible(point, camera, pose)) {
        out.push_back(point);
        break;
      }
    }
  }
  return out;
}

map::DepthFrame AnalyticScene::render(const map::PinholeCamera& camera,
                                      const Eigen::Isometry3d& world_from_camera) const {
  map::DepthFrame frame;
  frame.camera = camera;
  frame.world_from_camera = world_from_camera;
  frame.depth_m.resize(static_cast<std::size_t>(camera.width) * camera.height);
  const Eigen::Vector3d origin = world_from_camera.translation();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray((u + 0.5 - camera.cx) / camera.fx,
                                (v + 0.5 - camera.cy) / camera.fy, 1.0);
      const auto t = ray_length(origin, world_from_camera.rotation() * ray);
      // With ray.z = 1 the ray parameter is the planar depth.
      float depth = std::numeric_limits<float>::infinity();
      if (t && *t <= camera.max_range_m) depth = static_cast<float>(*t);
      frame.depth_m[static_cast<std::size_t>(v) * camera.width + u] = depth;
    }
  }
  return frame;
}

map::PinholeCamera test_camera(int width, int height) {
  map::PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = width / 2.0;  // 90 degrees horizontally
  camera.fy = height / 2.0 / std::tan(73.7 / 2.0 * std::numbers::pi / 180.0);
  camera.cx = width / 2.0;
  camera.cy = height / 2.0;
  camera.min_range_m = 0.1;
  camera.max_range_m = 5.0;
  return camera;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.squaredNorm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

AnalyticScene room_scene() {
  AnalyticScene scene;
  scene.add(make_floor(0.0));
  // Walls thicker than the truncation band, so that no surface is "seen"
  // through one.
  scene.add(make_box({-6.0, -5.0, 0.0}, {-5.0, 5.0, 3.0}));
  scene.add(make_box({5.0, -5.0, 0.0}, {6.0, 5.0, 3.0}));
  scene.add(make_box({-5.0, -6.0, 0.0}, {5.0, -5.0, 3.0}));
  scene.add(make_box({-5.0, 5.0, 0.0}, {5.0, 6.0, 3.0}));
  scene.add(make_box({1.0, 1.0, 0.0}, {2.2, 2.0, 1.3}));
  scene.add(make_sphere({-2.0, 1.5, 1.2}, 0.7));
  return scene;
}

std::vector<Eigen::Isometry3d> room_viewpoints(int count) {
  // Around the room's middle, alternately looking at the objects in the
  // middle and out at the walls.
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / count;
    const Eigen::Vector3d position(3.0 * std::cos(angle), 3.0 * std::sin(angle),
                                   i % 3 == 0 ? 2.6 : 1.4);
    const Eigen::Vector3d target =
        i % 2 == 0 ? Eigen::Vector3d(0.0, 0.0, 0.8)
                   : Eigen::Vector3d(6.0 * std::cos(angle + 0.8), 6.0 * std::sin(angle + 0.8), 0.8);
    poses.push_back(look_at(position, target));
  }
  return poses;
}

}  // namespace ipp::testing
