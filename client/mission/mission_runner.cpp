#include "mission_runner.h"

#include <unistd.h>

#include <fmt/format.h>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <thread>

#include "conversion/vector_conversion.h"
#include "interruption.h"
#include "local_server.h"
#include "mission_report.h"
#include "planner_link.h"
#include "sim_backend/depth_camera.h"
#include "sim_backend/ground_truth.h"
#include "sim_backend/mujoco_world.h"
#include "sim_backend/seed_streams.h"
#include "sim_backend/sensor_noise.h"
#include "sim_backend/top_view.h"
#include "sim_backend/trajectory_follower.h"

namespace ipp::client {
namespace {

using conversion::from_proto;
using conversion::to_proto;

// Rows are flushed as they come, for a mission cut short to leave what it
// measured; a row the disk refused fails the mission rather than leave a
// file short of rows behind a report that says it completed.
void check_written(const std::ofstream& file, const char* name) {
  if (!file)
    throw CommandError(std::string("writing ") + name + " failed: " + std::strerror(errno));
}

using Clock = std::chrono::steady_clock;

constexpr double kMinRange_m = 0.1;
// The limit of a server that states none (one older than the field).
constexpr uint32_t kDefaultBudgetLimit = 100000;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

ipp::v1::Box to_proto(const AxisBox& box) {
  ipp::v1::Box out;
  *out.mutable_min_m() = to_proto(box.min);
  *out.mutable_max_m() = to_proto(box.max);
  return out;
}

// From the mission's file name, whatever characters and length it has: the
// server takes printable ASCII ids of up to 128 characters.
std::string vehicle_id(const MissionSpec& spec) {
  std::string name = std::filesystem::path(spec.source_path).stem().string().substr(0, 64);
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  }
  return fmt::format("sim-{}-s{}-p{}", name, spec.seed, getpid());
}

ipp::v1::CreateSessionRequest session_request(const MissionSpec& spec,
                                              const sim::DepthCamera& camera) {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id(vehicle_id(spec));
  request.set_preset(spec.planner);
  request.set_config_yaml(spec.config_yaml);
  *request.mutable_bounds() = to_proto(spec.bounds);
  *request.mutable_target() = to_proto(spec.target);
  request.set_seed(spec.seed);
  request.set_mode(spec.real_time ? ipp::v1::PLANNING_MODE_REAL_TIME
                                  : ipp::v1::PLANNING_MODE_LOCK_STEP);
  auto* model = request.mutable_camera();
  auto* intrinsics = model->mutable_intrinsics();
  intrinsics->set_width_px(camera.spec().width);
  intrinsics->set_height_px(camera.spec().height);
  intrinsics->set_fx_px(camera.focal_length_px());
  intrinsics->set_fy_px(camera.focal_length_px());
  intrinsics->set_cx_px(camera.spec().width / 2.0);
  intrinsics->set_cy_px(camera.spec().height / 2.0);
  model->set_min_range_m(kMinRange_m);
  model->set_max_range_m(camera.spec().max_range_m);
  return request;
}

Eigen::Quaterniond level_orientation(double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
}

std::vector<sim::ReferencePoint> reference_of(const ipp::v1::NextTrajectoryResponse& segment) {
  std::vector<sim::ReferencePoint> reference;
  for (const auto& p : segment.points()) {
    reference.push_back({p.time_from_start_s(), from_proto(p.position_m()), p.yaw_rad(),
                         from_proto(p.velocity_mps())});
  }
  return reference;
}

std::string reason_name(ipp::v1::SegmentReason reason) {
  switch (reason) {
    case ipp::v1::SEGMENT_REASON_NORMAL:
      return "normal";
    case ipp::v1::SEGMENT_REASON_BACKTRACKING:
      return "backtracking";
    case ipp::v1::SEGMENT_REASON_FINISHED:
      return "finished";
    default:
      return "unspecified";
  }
}

// One mission in flight: the world, the vehicle and its sensors on one side,
// the planning session on the other.
class Mission {
 public:
  Mission(const MissionSpec& spec, const MissionOptions& options, const std::string& server)
      : spec_(spec),
        options_(options),
        world_(spec.scene_path, {spec.vehicle_collision_radius_m, spec.camera.vertical_fov_deg}),
        camera_(world_, {spec.camera.width_px, spec.camera.height_px, spec.camera.max_range_m}),
        depth_noise_(spec.camera.depth_noise_coefficient,
                     sim::seed_of(spec.seed, sim::RandomSource::kDepthNoise)),
        pose_noise_(pose_noise_limits(spec.pose_noise),
                    sim::seed_of(spec.seed, sim::RandomSource::kPoseNoise)),
        truth_(ground_truth(spec, world_)),
        link_(client_options(options, server)),
        follower_(sim::DynamicLimits{}, spec.start_position, spec.start_yaw_rad),
        // Opened before anything is flown: an output that cannot be written
        // fails the mission at once, not once its flight is over.
        metrics_file_(open_output(std::filesystem::path(options.out_dir) / "metrics.csv")),
        tree_file_(open_output(std::filesystem::path(options.out_dir) / "tree.csv")) {
    record_.spec = spec;
    record_.server = server;
    metrics_file_ << metrics_csv_header();
    tree_file_ << tree_csv_header();
  }

  MissionRecord run() {
    const auto& session = link_.create_session(session_request(spec_, camera_));
    record_.session_id = session.session_id();
    const auto& planner = session.config().planner();
    follower_ = sim::TrajectoryFollower(
        {planner.max_velocity_mps(), planner.max_acceleration_mps2(), planner.max_yaw_rate_radps()},
        spec_.start_position, spec_.start_yaw_rad);
    truncation_m_ =
        session.config().map().voxel_size_m() * session.config().map().truncation_voxels();
    start_ = Clock::now();
    try {
      fly();
      finish_with_server();
    } catch (const std::runtime_error& e) {
      record_.failure = e.what();
      salvage_from_server();
    }
    end_progress_line();
    end_session();
    record_.link_recoveries = link_.recoveries();
    record_.sim_time_s = time_s_;
    record_.wall_time_s = seconds_since(start_);
    record_.surface_points = truth_.surface_points;
    record_.truncation_m = truncation_m_;
    record_.top_view = sim::top_view(world_, {spec_.bounds.min, spec_.bounds.max},
                                     spec_.evaluation.top_view_cell_m);
    return std::move(record_);
  }

 private:
  static sim::PoseNoiseLimits pose_noise_limits(const PoseNoiseSpec& spec) {
    const double to_rad = std::numbers::pi / 180.0;
    sim::PoseNoiseLimits limits;
    limits.position_m = spec.position_m;
    limits.roll_pitch_rad = spec.roll_pitch_deg * to_rad;
    limits.yaw_rad = spec.yaw_deg * to_rad;
    return limits;
  }

  static sim::GroundTruth ground_truth(const MissionSpec& spec, const sim::MujocoWorld& world) {
    sim::GroundTruthSpacing spacing;
    spacing.surface_m = spec.evaluation.surface_spacing_m;
    spacing.volume_m = spec.evaluation.volume_spacing_m;
    try {
      return sim::sample_ground_truth(world, {spec.target.min, spec.target.max}, spacing,
                                      spec.seed);
    } catch (const std::runtime_error& e) {
      throw CommandError(std::string("evaluation.surface_spacing_m: ") + e.what());
    }
  }

  static ClientOptions client_options(const MissionOptions& options, const std::string& server) {
    ClientOptions client = options.client;
    // A local server that stopped answering has failed; it does not come
    // back. It is plaintext and takes no tokens.
    if (options.server.empty()) {
      client.reconnect_s = 0.0;
      client.credentials = {};
    }
    client.server = server;
    return client;
  }

  void fly() {
    if (!place_vehicle()) return;
    capture_frame();
    evaluate();
    double flown_s = 1.0 / spec_.camera.rate_hz;
    while (time_s_ < spec_.duration_s - 1e-9 && !record_.collided) {
      stop_if_interrupted();
      link_.wait_for_acks();
      const auto segment = link_.next_trajectory(budget(flown_s));
      ++record_.segments_by_reason[reason_name(segment.reason())];
      if (segment.reason() == ipp::v1::SEGMENT_REASON_FINISHED) {
        record_.finished = true;
        break;
      }
      ++segment_index_;
      follower_.follow(reference_of(segment));
      flown_s = fly_segment();
    }
  }

  static void stop_if_interrupted() {
    if (const char* signal_name = InterruptionGuard::received()) {
      throw CommandError(std::string("interrupted by ") + signal_name);
    }
  }

  // Within the server's limit, which it would refuse a larger one for.
  std::optional<uint32_t> budget(double flown_s) const {
    if (spec_.real_time) return std::nullopt;
    const uint32_t stated = link_.session().max_budget_expansions();
    return static_cast<uint32_t>(std::min<double>(stated > 0 ? stated : kDefaultBudgetLimit,
                                                  std::round(spec_.expansions_per_s * flown_s)));
  }

  // Flies the current segment to its end (or the mission's); returns the
  // simulated time it took. A segment without motion still lets one camera
  // period pass, so that time (and the planner's budget) always advances.
  double fly_segment() {
    const double begin_s = time_s_;
    const double min_s = 1.0 / spec_.camera.rate_hz;
    while (time_s_ < spec_.duration_s - 1e-9) {
      stop_if_interrupted();
      if (follower_.done() && time_s_ - begin_s >= min_s - 1e-9) break;
      const Eigen::Vector3d before = follower_.position();
      follower_.step(spec_.step_s);
      time_s_ += spec_.step_s;
      record_.distance_m += (follower_.position() - before).norm();
      record_.max_speed_mps = std::max(record_.max_speed_mps, follower_.velocity().norm());
      record_.max_tracking_error_m =
          std::max(record_.max_tracking_error_m, follower_.tracking_error_m());
      if (!place_vehicle()) break;
      if (spec_.real_time) keep_pace();
      if (time_s_ >= next_frame_s_ - 1e-9) capture_frame();
      if (time_s_ >= next_evaluation_s_ - 1e-9) evaluate();
    }
    return time_s_ - begin_s;
  }

  // Moves the MAV to the follower's pose and records it; false on contact.
  bool place_vehicle() {
    world_.set_vehicle_pose(follower_.position(), level_orientation(follower_.yaw_rad()));
    record_.trajectory.push_back(
        {time_s_, follower_.position(), follower_.yaw_rad(), follower_.velocity(), segment_index_});
    Eigen::Vector3d contact;
    if (!world_.in_collision(&contact)) return true;
    record_.collided = true;
    record_.collision_time_s = time_s_;
    record_.collision_point = contact;
    return false;
  }

  void keep_pace() const {
    std::this_thread::sleep_until(start_ + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(time_s_)));
  }

  void capture_frame() {
    auto depth = camera_.render();
    depth_noise_.apply(depth);
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.translate(follower_.position());
    truth.rotate(level_orientation(follower_.yaw_rad()));
    const Eigen::Isometry3d sensed = pose_noise_.apply(truth);

    ipp::v1::SensorFrame frame;
    frame.set_sequence_number(++record_.frames_sent);
    frame.set_timestamp_s(time_s_);
    *frame.mutable_body_pose()->mutable_position_m() = to_proto(sensed.translation());
    const Eigen::Quaterniond q(sensed.rotation());
    auto* orientation = frame.mutable_body_pose()->mutable_orientation();
    orientation->set_w(q.w());
    orientation->set_x(q.x());
    orientation->set_y(q.y());
    orientation->set_z(q.z());
    auto* image = frame.mutable_depth();
    image->set_width_px(camera_.spec().width);
    image->set_height_px(camera_.spec().height);
    image->set_encoding(ipp::v1::DEPTH_ENCODING_FLOAT32_M);
    std::string bytes(depth.size() * sizeof(float), '\0');
    std::memcpy(bytes.data(), depth.data(), bytes.size());
    image->set_data(std::move(bytes));
    link_.send_frame(std::move(frame));
    next_frame_s_ += 1.0 / spec_.camera.rate_hz;
  }

  void evaluate() {
    const auto begin = Clock::now();
    link_.wait_for_acks();
    MetricsRow row;
    row.sim_time_s = time_s_;
    auto surface_samples = link_.query(truth_.surface_points);
    row.quality =
        sim::evaluate_map(surface_samples, link_.query(truth_.free_points), truncation_m_);
    row.distance_m = record_.distance_m;
    row.tree_size = link_.stats().tree_size();
    tree_file_ << tree_csv_lines(time_s_, link_.tree()) << std::flush;
    check_written(tree_file_, "tree.csv");
    record_.evaluation_wall_s += seconds_since(begin);
    row.wall_time_s = seconds_since(start_);
    // With the row, so that the error cloud matches the last metrics.
    record_.final_surface_samples = std::move(surface_samples);
    record_.metrics.push_back(row);
    metrics_file_ << metrics_csv_line(row) << std::flush;
    check_written(metrics_file_, "metrics.csv");
    next_evaluation_s_ += spec_.evaluation.interval_s;
    report_progress(row);
  }

  void report_progress(const MetricsRow& row) const {
    if (!options_.progress) return;
    const bool terminal = isatty(STDERR_FILENO) != 0;
    std::cerr << fmt::format(
        "{}t {:7.1f}/{:.0f} s  explored {:5.1f} %  surface {:5.1f} %  error {:>8}  "
        "tree {:5}  flown {:6.1f} m  wall {:6.1f} s{}",
        terminal ? "\r" : "", row.sim_time_s, spec_.duration_s, 100.0 * row.quality.explored_ratio,
        100.0 * row.quality.surface_coverage, error_text(row.quality.mean_error_m), row.tree_size,
        row.distance_m, row.wall_time_s, terminal ? "" : "\n");
    std::cerr.flush();
  }

  // The last evaluation, the planner's figures and the final map.
  void finish_with_server() {
    if (record_.metrics.empty() || record_.metrics.back().sim_time_s < time_s_) evaluate();
    download_results();
  }

  // After a failure, what the server can still give, unless it failed while
  // giving it. A server that is gone refuses every call, so the first refusal
  // ends the attempt rather than each call waiting out its deadline in turn.
  void salvage_from_server() {
    if (downloading_) return;
    try {
      download_results();
    } catch (const std::runtime_error&) {
      // The failure already recorded says why; the outputs missing show what.
    }
  }

  void download_results() {
    downloading_ = true;
    record_.final_stats = link_.stats();
    const std::filesystem::path out(options_.out_dir);
    link_.download_mesh((out / "mesh.ply").string());
    link_.download_occupancy_map((out / "map.bt").string());
  }

  // A session the server keeps after the mission is no lost result: the
  // mission's outcome stands, with a warning unless it failed already.
  void end_session() {
    try {
      link_.close();
    } catch (const std::runtime_error& e) {
      if (record_.failure.empty()) {
        std::cerr << "warning: " << e.what() << "; the session may stay on the server\n";
      }
    }
  }

  void end_progress_line() const {
    if (options_.progress && isatty(STDERR_FILENO) != 0) std::cerr << "\n";
  }

  const MissionSpec& spec_;
  const MissionOptions& options_;
  sim::MujocoWorld world_;
  sim::DepthCamera camera_;
  sim::DepthNoise depth_noise_;
  sim::PoseNoise pose_noise_;
  sim::GroundTruth truth_;
  PlannerLink link_;
  sim::TrajectoryFollower follower_;
  MissionRecord record_;
  std::ofstream metrics_file_;
  std::ofstream tree_file_;
  Clock::time_point start_;
  double truncation_m_ = 0.3;
  double time_s_ = 0.0;
  double next_frame_s_ = 0.0;
  double next_evaluation_s_ = 0.0;
  int segment_index_ = 0;
  bool downloading_ = false;
};

}  // namespace

MissionRecord run_mission(const MissionSpec& spec, const MissionOptions& options) {
  prepare_mission_outputs(options.out_dir);
  std::unique_ptr<LocalServer> local;
  std::string server = options.server;
  if (server.empty()) {
    local = std::make_unique<LocalServer>(
        find_server_binary(), (std::filesystem::path(options.out_dir) / "server.log").string());
    server = local->address();
  }
  try {
    return Mission(spec, options, server).run();
  } catch (const std::runtime_error& e) {
    // MuJoCo and file errors arrive as runtime_error; report them as the
    // command's failure.
    if (dynamic_cast<const CommandError*>(&e) != nullptr) throw;
    throw CommandError(e.what());
  }
}

}  // namespace ipp::client
