#include "world_command.h"

#include <fmt/format.h>

#include <iostream>
#include <limits>
#include <map>
#include <memory>

#include "number_range.h"
#include "sim_backend/mujoco_world.h"

namespace ipp::client {
namespace {

struct CheckArguments {
  std::string world_path;
  std::vector<double> start;
  double radius_m = 0.6;
};

const char* geom_type_name(int type) {
  switch (type) {
    case mjGEOM_PLANE:
      return "plane";
    case mjGEOM_HFIELD:
      return "height field";
    case mjGEOM_SPHERE:
      return "sphere";
    case mjGEOM_CAPSULE:
      return "capsule";
    case mjGEOM_ELLIPSOID:
      return "ellipsoid";
    case mjGEOM_CYLINDER:
      return "cylinder";
    case mjGEOM_BOX:
      return "box";
    case mjGEOM_MESH:
      return "mesh";
    default:
      return "other";
  }
}

// Half extents of the geom's axis-aligned bounding box in the world.
Eigen::Vector3d half_extent(const mjModel* m, const mjData* d, int g) {
  const double* size = m->geom_size + 3 * g;
  Eigen::Vector3d local;
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID:
      local = {size[0], size[1], size[2]};
      break;
    case mjGEOM_SPHERE:
      local = Eigen::Vector3d::Constant(size[0]);
      break;
    case mjGEOM_CAPSULE:
      local = {size[0], size[0], size[1] + size[0]};
      break;
    case mjGEOM_CYLINDER:
      local = {size[0], size[0], size[1]};
      break;
    default:
      return Eigen::Vector3d::Constant(m->geom_rbound[g]);
  }
  // MuJoCo's rotation matrices are row-major.
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(d->geom_xmat +
                                                                                9 * g);
  return rotation.cwiseAbs() * local;
}

void check(const CheckArguments& args) {
  std::unique_ptr<sim::MujocoWorld> world;
  try {
    world = std::make_unique<sim::MujocoWorld>(args.world_path, sim::VehicleSpec{args.radius_m});
  } catch (const std::runtime_error& e) {
    throw CommandError(e.what());
  }
  const mjModel* m = world->model();
  std::map<std::string, int> by_type;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  int geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] == sim::kVehicleGeomGroup) continue;
    ++geoms;
    ++by_type[geom_type_name(m->geom_type[g])];
    if (m->geom_type[g] == mjGEOM_PLANE) continue;  // unbounded
    const Eigen::Vector3d centre(world->data()->geom_xpos + 3 * g);
    const Eigen::Vector3d half = half_extent(m, world->data(), g);
    low = low.cwiseMin(centre - half);
    high = high.cwiseMax(centre + half);
  }
  std::string types;
  for (const auto& [type, count] : by_type) {
    types += fmt::format("{}{} {}", types.empty() ? "" : ", ", count, type);
  }
  std::cout << fmt::format("world {}: {} geoms ({})\n", args.world_path, geoms, types);
  if (low.allFinite()) {
    std::cout << fmt::format(
        "extent of its bounded geoms: x [{:.2f}, {:.2f}]  y [{:.2f}, {:.2f}]  z [{:.2f}, {:.2f}] "
        "m\n",
        low.x(), high.x(), low.y(), high.y(), low.z(), high.z());
  }
  if (args.start.empty()) return;
  const Eigen::Vector3d start(args.start[0], args.start[1], args.start[2]);
  if (!start.allFinite()) throw CommandError("--start: must hold three finite numbers");
  world->set_vehicle_pose(start, Eigen::Quaterniond::Identity());
  Eigen::Vector3d contact;
  if (world->in_collision(&contact)) {
    throw CommandError(fmt::format(
        "a {:.2f} m vehicle at ({:.2f}, {:.2f}, {:.2f}) touches the world near ({:.2f}, {:.2f}, "
        "{:.2f})",
        args.radius_m, start.x(), start.y(), start.z(), contact.x(), contact.y(), contact.z()));
  }
  std::cout << fmt::format("a {:.2f} m vehicle at ({:.2f}, {:.2f}, {:.2f}) is free\n",
                           args.radius_m, start.x(), start.y(), start.z());
}

}  // namespace

void add_world_command(CLI::App& app, const ClientOptions& /*options*/) {
  auto* world = app.add_subcommand("world", "Simulator worlds (MJCF)");
  world->require_subcommand(1);
  auto* command =
      world->add_subcommand("check", "Load a world as missions do; list its geoms and extent");
  auto args = std::make_shared<CheckArguments>();
  command->add_option("world", args->world_path, "MJCF file")->required()->check(CLI::ExistingFile);
  command->add_option("--start", args->start, "Check a vehicle at x,y,z for contact")
      ->expected(3)
      ->delimiter(',');
  command->add_option("--radius-m", args->radius_m, "The vehicle's collision radius")
      ->capture_default_str()
      ->check(number_in(0.001, 100.0));
  command->callback([args] { check(*args); });
}

}  // namespace ipp::client
