#include "session_commands.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>

#include "ipp/v1/planner_service.grpc.pb.h"
#include "number_range.h"
#include "output.h"
#include "planner_calls.h"
#include "text_file.h"

namespace ipp::client {
namespace {

struct CreateArguments {
  std::string vehicle_id;
  std::string preset;
  std::string config_path;
  std::vector<double> bounds;
  std::vector<double> target;
  uint64_t seed = 0;
  std::string mode = "lock-step";
  std::vector<uint32_t> image_size;
  std::vector<double> fov_deg;
  double max_range_m = 0.0;
};

ipp::v1::Box to_box(const std::vector<double>& corners) {
  ipp::v1::Box box;
  box.mutable_min_m()->set_x(corners[0]);
  box.mutable_min_m()->set_y(corners[1]);
  box.mutable_min_m()->set_z(corners[2]);
  box.mutable_max_m()->set_x(corners[3]);
  box.mutable_max_m()->set_y(corners[4]);
  box.mutable_max_m()->set_z(corners[5]);
  return box;
}

// A pinhole camera with the given field of view; the server fills the mount.
ipp::v1::CameraModel camera_from_fov(const CreateArguments& args) {
  const double to_rad = std::numbers::pi / 180.0;
  const auto width = args.image_size.empty() ? 640u : args.image_size[0];
  const auto height = args.image_size.empty() ? 480u : args.image_size[1];
  const double hfov = args.fov_deg.empty() ? 90.0 : args.fov_deg[0];
  const double vfov = args.fov_deg.empty() ? 73.7 : args.fov_deg[1];
  ipp::v1::CameraModel camera;
  auto* intrinsics = camera.mutable_intrinsics();
  intrinsics->set_width_px(width);
  intrinsics->set_height_px(height);
  intrinsics->set_fx_px(width / 2.0 / std::tan(hfov * to_rad / 2.0));
  intrinsics->set_fy_px(height / 2.0 / std::tan(vfov * to_rad / 2.0));
  intrinsics->set_cx_px(width / 2.0);
  intrinsics->set_cy_px(height / 2.0);
  camera.set_min_range_m(0.1);
  camera.set_max_range_m(args.max_range_m > 0.0 ? args.max_range_m : 5.0);
  return camera;
}

ipp::v1::CreateSessionRequest create_request(const CreateArguments& args) {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id(args.vehicle_id);
  request.set_preset(args.preset);
  if (!args.config_path.empty()) request.set_config_yaml(read_text_file(args.config_path));
  *request.mutable_bounds() = to_box(args.bounds);
  if (!args.target.empty()) *request.mutable_target() = to_box(args.target);
  request.set_seed(args.seed);
  request.set_mode(args.mode == "real-time" ? ipp::v1::PLANNING_MODE_REAL_TIME
                                            : ipp::v1::PLANNING_MODE_LOCK_STEP);
  if (!args.image_size.empty() || !args.fov_deg.empty() || args.max_range_m > 0.0) {
    *request.mutable_camera() = camera_from_fov(args);
  }
  return request;
}

void print_session(const ClientOptions& options, const ipp::v1::Session& session) {
  std::cout << (options.json ? to_json(session) + "\n" : describe_session(session));
}

void add_create(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand("create", "Create a planning session for a vehicle");
  auto args = std::make_shared<CreateArguments>();
  command->add_option("--vehicle", args->vehicle_id, "Vehicle id")->required();
  command->add_option("--bounds", args->bounds, "Map bounds: xmin,ymin,zmin,xmax,ymax,zmax (m)")
      ->required()
      ->expected(6)
      ->delimiter(',');
  command->add_option("--target", args->target, "Rewarded region, same form (default: bounds)")
      ->expected(6)
      ->delimiter(',');
  command->add_option("--preset", args->preset, "reconstruction, exploration or rh-nbvp");
  command->add_option("--config", args->config_path, "YAML overrides (map:, planner:)")
      ->check(CLI::ExistingFile);
  command->add_option("--seed", args->seed, "Seed of every random choice")
      ->default_val(0)
      ->check(whole_number_in(0, std::numeric_limits<uint64_t>::max()));
  command->add_option("--mode", args->mode, "lock-step or real-time")
      ->check(CLI::IsMember({"lock-step", "real-time"}))
      ->default_val("lock-step");
  // The ranges a mission file's camera is held to.
  command->add_option("--image-size", args->image_size, "Camera image: WIDTH,HEIGHT (px)")
      ->expected(2)
      ->delimiter(',')
      ->check(whole_number_in(8, 4096));
  command->add_option("--fov-deg", args->fov_deg, "Camera field of view: H,V (degrees)")
      ->expected(2)
      ->delimiter(',')
      ->check(number_in(1.0, 170.0));
  command->add_option("--max-range-m", args->max_range_m, "Camera range (m)")
      ->check(number_in(0.5, 100.0));
  command->callback([&options, args] {
    print_session(options, PlannerCalls(options).create_session(create_request(*args)));
  });
}

void add_get(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand("get", "Show one session and its resolved configuration");
  auto id = std::make_shared<std::string>();
  command->add_option("session_id", *id, "Session id")->required();
  command->callback(
      [&options, id] { print_session(options, PlannerCalls(options).get_session(*id)); });
}

void add_list(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand("list", "List the server's sessions");
  auto vehicle = std::make_shared<std::string>();
  command->add_option("--vehicle", *vehicle, "Only this vehicle's sessions");
  command->callback([&options, vehicle] {
    const auto response = PlannerCalls(options).list_sessions(*vehicle);
    std::cout << (options.json ? to_json(response) + "\n" : session_table(response));
  });
}

void add_delete(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand("delete", "Delete a session and everything it holds");
  auto id = std::make_shared<std::string>();
  command->add_option("session_id", *id, "Session id")->required();
  command->callback([&options, id] {
    if (!PlannerCalls(options).delete_session(*id)) {
      std::cerr << "DeleteSession: " << *id
                << " was gone when the call was repeated after the link dropped: deleted "
                   "by the attempt whose answer was lost, or by someone else\n";
    }
    std::cout << (options.json ? "{\"deleted\": \"" + *id + "\"}\n" : "deleted " + *id + "\n");
  });
}

}  // namespace

void add_session_commands(CLI::App& app, const ClientOptions& options) {
  auto* session = app.add_subcommand("session", "Manage planning sessions");
  session->require_subcommand(1);
  add_create(*session, options);
  add_get(*session, options);
  add_list(*session, options);
  add_delete(*session, options);
}

}  // namespace ipp::client
