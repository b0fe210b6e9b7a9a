#include "output.h"

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include "connection.h"

namespace ipp::client {
namespace {

std::string format_vector(const ipp::v1::Vector3& v) {
  return fmt::format("[{:g}, {:g}, {:g}]", v.x(), v.y(), v.z());
}

std::string format_box(const ipp::v1::Box& box) {
  return format_vector(box.min_m()) + " .. " + format_vector(box.max_m());
}

std::string mode_name(ipp::v1::PlanningMode mode) {
  return mode == ipp::v1::PLANNING_MODE_REAL_TIME ? "real-time" : "lock-step";
}

}  // namespace

std::string to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) throw CommandError("cannot print JSON: " + status.ToString());
  return out;
}

std::string describe_session(const ipp::v1::Session& session) {
  const auto& planner = session.config().planner();
  const auto& intrinsics = session.camera().intrinsics();
  return fmt::format(
      "session  {}\n"
      "vehicle  {}{}\n"
      "preset   {} (gain {}, value {}, {} tree)\n"
      "mode     {}, seed {}\n"
      "bounds   {}\n"
      "target   {}\n"
      "camera   {}x{} px, fx {:g} fy {:g}, range {:g}-{:g} m\n"
      "voxel    {:g} m\n"
      "frames   {}, tree nodes {}{}\n",
      session.session_id(), session.vehicle_id(),
      session.client().empty() ? "" : " (client " + session.client() + ")", session.preset(),
      ipp::v1::GainKind_Name(planner.gain()), ipp::v1::ValueKind_Name(planner.value()),
      planner.persistent_tree() ? "persistent" : "per-step", mode_name(session.mode()),
      session.seed(), format_box(session.bounds()), format_box(session.target()),
      intrinsics.width_px(), intrinsics.height_px(), intrinsics.fx_px(), intrinsics.fy_px(),
      session.camera().min_range_m(), session.camera().max_range_m(),
      session.config().map().voxel_size_m(), session.frames_integrated(), session.tree_size(),
      (session.budgets_under_way() == 0
           ? ""
           : fmt::format(", {} planning budget(s) under way", session.budgets_under_way())) +
          (session.calls_waiting() == 0
               ? ""
               : fmt::format(", {} call(s) waiting for the map", session.calls_waiting())));
}

std::string session_table(const ipp::v1::ListSessionsResponse& sessions) {
  if (sessions.sessions().empty()) return "no sessions\n";
  std::string out = fmt::format("{:<20} {:<24} {:<16} {:<10} {:>8} {:>6}\n", "SESSION", "VEHICLE",
                                "PRESET", "MODE", "FRAMES", "TREE");
  for (const auto& s : sessions.sessions()) {
    out += fmt::format("{:<20} {:<24} {:<16} {:<10} {:>8} {:>6}\n", s.session_id(), s.vehicle_id(),
                       s.preset(), mode_name(s.mode()), s.frames_integrated(), s.tree_size());
  }
  return out;
}

}  // namespace ipp::client
