#include "world_command.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "number_range.h"
#include "sim_backend/geom_bounds.h"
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

// A vehicle placed at the start, and where it touches the world if it does.
struct StartCheck {
  Eigen::Vector3d position;
  std::optional<Eigen::Vector3d> contact;
};

std::string vector_text(const Eigen::Vector3d& v) {
  return fmt::format("({:.2f}, {:.2f}, {:.2f})", v.x(), v.y(), v.z());
}

nlohmann::json vector_json(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

void check(const CheckArguments& args, bool json) {
  std::unique_ptr<sim::MujocoWorld> world;
  try {
    world = std::make_unique<sim::MujocoWorld>(args.world_path, sim::VehicleSpec{args.radius_m});
  } catch (const std::runtime_error& e) {
    throw CommandError(e.what());
  }
  const mjModel* m = world->model();
  std::map<std::string, int> by_type;
  Eigen::AlignedBox3d extent;  // empty until extended
  int geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] == sim::kVehicleGeomGroup) continue;
    ++geoms;
    ++by_type[geom_type_name(m->geom_type[g])];
    if (const auto bounds = sim::world_bounds(m, world->data(), g)) extent.extend(*bounds);
  }
  std::optional<StartCheck> start;
  if (!args.start.empty()) {
    start = StartCheck{{args.start[0], args.start[1], args.start[2]}, std::nullopt};
    if (!start->position.allFinite()) throw CommandError("--start: must hold three finite numbers");
    world->set_vehicle_pose(start->position, Eigen::Quaterniond::Identity());
    Eigen::Vector3d contact;
    if (world->in_collision(&contact)) start->contact = contact;
  }
  if (json) {
    nlohmann::json out{{"world", args.world_path}, {"geoms", geoms}, {"types", by_type}};
    if (!extent.isEmpty()) {
      out["extent"] = {{"min_m", vector_json(extent.min())}, {"max_m", vector_json(extent.max())}};
    }
    if (start) {
      out["start"] = {{"position_m", vector_json(start->position)},
                      {"radius_m", args.radius_m},
                      {"free", !start->contact}};
      if (start->contact) out["start"]["contact_m"] = vector_json(*start->contact);
    }
    std::cout << out.dump() << "\n";
  } else {
    std::string types;
    for (const auto& [type, count] : by_type) {
      types += fmt::format("{}{} {}", types.empty() ? "" : ", ", count, type);
    }
    std::cout << fmt::format("world {}: {} geoms ({})\n", args.world_path, geoms, types);
    if (!extent.isEmpty()) {
      const Eigen::Vector3d& low = extent.min();
      const Eigen::Vector3d& high = extent.max();
      std::cout << fmt::format(
          "extent of its bounded geoms: x [{:.2f}, {:.2f}]  y [{:.2f}, {:.2f}]  z [{:.2f}, "
          "{:.2f}] m\n",
          low.x(), high.x(), low.y(), high.y(), low.z(), high.z());
    }
    if (start && !start->contact) {
      std::cout << fmt::format("a {:.2f} m vehicle at {} is free\n", args.radius_m,
                               vector_text(start->position));
    }
  }
  if (start && start->contact) {
    throw CommandError(fmt::format("a {:.2f} m vehicle at {} touches the world near {}",
                                   args.radius_m, vector_text(start->position),
                                   vector_text(*start->contact)));
  }
}

}  // namespace

void add_world_command(CLI::App& app, const ClientOptions& options) {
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
  command->callback([&options, args] { check(*args, options.json); });
}

}  // namespace ipp::client
