#include "request_validation.h"

#include <google/protobuf/descriptor.h>

#include <array>
#include <cmath>

#include "camera_defaults.h"
#include "config_conversion.h"
#include "request_error.h"

namespace ipp::service {
namespace {

using google::protobuf::FieldDescriptor;

constexpr double kQuaternionNormTolerance = 1e-3;
constexpr std::size_t kMaxIdLength = 128;
// Voxel indices of coordinates this far out (and a map extent beyond) stay
// far from overflowing at the finest voxel size.
constexpr double kMaxCoordinateM = 1e6;
constexpr const char* kAxes[] = {"x", "y", "z"};

double field_as_double(const google::protobuf::Message& m, const FieldDescriptor& f, int index) {
  const auto* r = m.GetReflection();
  if (f.cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
    return index < 0 ? r->GetDouble(m, &f) : r->GetRepeatedDouble(m, &f, index);
  }
  return index < 0 ? r->GetFloat(m, &f) : r->GetRepeatedFloat(m, &f, index);
}

void require_local_coordinate(double coordinate, const std::string& path) {
  require_field(std::abs(coordinate) <= kMaxCoordinateM, path,
                "must lie within 1e6 m of the origin (a local frame)");
}

// The camera a session is to have, and the field a message names it by: a
// request that leaves it out gets the default, checked as a sent one is.
struct SessionCamera {
  ipp::v1::CameraModel camera;
  std::string path;
};
SessionCamera camera_of(const ipp::v1::CreateSessionRequest& request) {
  if (request.has_camera()) return {request.camera(), "camera"};
  return {default_camera(), "camera (default)"};
}

std::array<double, 3> extents_of(const ipp::v1::Box& box) {
  return {box.max_m().x() - box.min_m().x(), box.max_m().y() - box.min_m().y(),
          box.max_m().z() - box.min_m().z()};
}

}  // namespace

bool within_reach(const ipp::v1::Vector3& p, const ipp::v1::Box& box, double margin_m) {
  const auto& low = box.min_m();
  const auto& high = box.max_m();
  return p.x() >= low.x() - margin_m && p.y() >= low.y() - margin_m &&
         p.z() >= low.z() - margin_m && p.x() <= high.x() + margin_m &&
         p.y() <= high.y() + margin_m && p.z() <= high.z() + margin_m;
}

void validate_finite_numbers(const google::protobuf::Message& message, const std::string& path) {
  const auto* reflection = message.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  reflection->ListFields(message, &fields);
  for (const FieldDescriptor* field : fields) {
    const std::string field_path = path.empty() ? field->name() : path + "." + field->name();
    const auto type = field->cpp_type();
    if (type == FieldDescriptor::CPPTYPE_MESSAGE) {
      if (field->is_map()) continue;
      if (!field->is_repeated()) {
        validate_finite_numbers(reflection->GetMessage(message, field), field_path);
        continue;
      }
      for (int i = 0; i < reflection->FieldSize(message, field); ++i) {
        validate_finite_numbers(reflection->GetRepeatedMessage(message, field, i),
                                field_path + "[" + std::to_string(i) + "]");
      }
      continue;
    }
    if (type != FieldDescriptor::CPPTYPE_DOUBLE && type != FieldDescriptor::CPPTYPE_FLOAT) continue;
    if (!field->is_repeated()) {
      require_field(std::isfinite(field_as_double(message, *field, -1)), field_path,
                    "must be finite");
      continue;
    }
    for (int i = 0; i < reflection->FieldSize(message, field); ++i) {
      require_field(std::isfinite(field_as_double(message, *field, i)),
                    field_path + "[" + std::to_string(i) + "]", "must be finite");
    }
  }
}

void validate_session_id(const std::string& id, const std::string& path) {
  require_field(!id.empty(), path, "required");
  require_field(id.size() <= kMaxIdLength, path, "longer than 128 characters");
  for (const char c : id) {
    require_field(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_', path,
                  "may hold only letters, digits, '-' and '_'");
  }
}

void validate_printable_name(const std::string& id, const std::string& path) {
  require_field(!id.empty(), path, "required");
  require_field(id.size() <= kMaxIdLength, path, "longer than 128 characters");
  for (const char c : id) {
    require_field(std::isprint(static_cast<unsigned char>(c)), path,
                  "may hold only printable ASCII characters");
  }
}

void validate_quaternion(const ipp::v1::Quaternion& q, const std::string& path) {
  validate_finite_numbers(q, path);
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  require_field(std::abs(norm - 1.0) <= kQuaternionNormTolerance, path,
                "must be a unit quaternion (norm " + format_number(norm) + ")");
}

void validate_pose(const ipp::v1::Pose& pose, const std::string& path) {
  require_field(pose.has_position_m(), path + ".position_m", "required");
  require_field(pose.has_orientation(), path + ".orientation", "required");
  validate_finite_numbers(pose.position_m(), path + ".position_m");
  const auto& p = pose.position_m();
  for (const double coordinate : {p.x(), p.y(), p.z()}) {
    require_local_coordinate(coordinate, path + ".position_m");
  }
  validate_quaternion(pose.orientation(), path + ".orientation");
}

void validate_box(const ipp::v1::Box& box, const std::string& path) {
  require_field(box.has_min_m(), path + ".min_m", "required");
  require_field(box.has_max_m(), path + ".max_m", "required");
  validate_finite_numbers(box, path);
  const double corners[] = {box.min_m().x(), box.min_m().y(), box.min_m().z(),
                            box.max_m().x(), box.max_m().y(), box.max_m().z()};
  for (const double coordinate : corners) require_local_coordinate(coordinate, path);
  const auto extents = extents_of(box);
  for (int axis = 0; axis < 3; ++axis) {
    require_field(
        extents[axis] > 0.0, path,
        std::string("max_m.") + kAxes[axis] + " must be greater than min_m." + kAxes[axis]);
  }
}

void require_extent_within(const ipp::v1::Box& box, double max_extent_m, const std::string& path) {
  const auto extents = extents_of(box);
  for (int axis = 0; axis < 3; ++axis) {
    require_within_limit(extents[axis] <= max_extent_m, path,
                         std::string("extent along ") + kAxes[axis] +
                             " exceeds the server limit of " + format_number(max_extent_m) + " m");
  }
}

void validate_intrinsics(const ipp::v1::CameraIntrinsics& intrinsics, const std::string& path) {
  validate_finite_numbers(intrinsics, path);
  const uint64_t width = intrinsics.width_px();
  const uint64_t height = intrinsics.height_px();
  require_field(width > 0, path + ".width_px", "must be > 0");
  require_field(height > 0, path + ".height_px", "must be > 0");
  require_field(intrinsics.fx_px() > 0.0, path + ".fx_px", "must be > 0");
  require_field(intrinsics.fy_px() > 0.0, path + ".fy_px", "must be > 0");
  require_field(intrinsics.cx_px() >= 0.0 && intrinsics.cx_px() <= static_cast<double>(width),
                path + ".cx_px", "must lie within [0, width_px]");
  require_field(intrinsics.cy_px() >= 0.0 && intrinsics.cy_px() <= static_cast<double>(height),
                path + ".cy_px", "must lie within [0, height_px]");
}

void require_pixels_within(const ipp::v1::CameraIntrinsics& intrinsics, const ServerLimits& limits,
                           const std::string& path) {
  const uint64_t width = intrinsics.width_px();
  const uint64_t height = intrinsics.height_px();
  require_within_limit(width * height <= limits.max_image_pixels, path,
                       std::to_string(width * height) + " pixels exceed the server limit of " +
                           std::to_string(limits.max_image_pixels));
}

void validate_camera(const ipp::v1::CameraModel& camera, const std::string& path) {
  require_field(camera.has_intrinsics(), path + ".intrinsics", "required");
  validate_intrinsics(camera.intrinsics(), path + ".intrinsics");
  if (camera.has_body_to_camera()) validate_pose(camera.body_to_camera(), path + ".body_to_camera");
  validate_finite_numbers(camera, path);
  require_field(camera.min_range_m() >= 0.0, path + ".min_range_m", "must be >= 0");
  require_field(camera.max_range_m() > camera.min_range_m(), path + ".max_range_m",
                "must be greater than min_range_m");
}

void require_camera_within(const ipp::v1::CameraModel& camera, const ServerLimits& limits,
                           const std::string& path) {
  require_pixels_within(camera.intrinsics(), limits, path + ".intrinsics");
  if (camera.has_body_to_camera()) {
    const auto& offset = camera.body_to_camera().position_m();
    require_within_limit(
        std::sqrt(offset.x() * offset.x() + offset.y() * offset.y() + offset.z() * offset.z()) <=
            limits.max_camera_range_m,
        path + ".body_to_camera.position_m", "lies farther from the body than max_camera_range_m");
  }
  require_within_limit(
      camera.max_range_m() <= limits.max_camera_range_m, path + ".max_range_m",
      "exceeds the server limit of " + format_number(limits.max_camera_range_m) + " m");
}

void validate_create_session(const ipp::v1::CreateSessionRequest& request,
                             const ServerLimits& limits) {
  validate_printable_name(request.vehicle_id(), "vehicle_id");
  if (!request.request_id().empty()) validate_printable_name(request.request_id(), "request_id");
  require_field(request.has_bounds(), "bounds", "required");
  validate_box(request.bounds(), "bounds");
  if (request.has_target()) {
    validate_box(request.target(), "target");
    require_field(within_reach(request.target().min_m(), request.bounds(), 0.0) &&
                      within_reach(request.target().max_m(), request.bounds(), 0.0),
                  "target", "must lie within bounds");
  }
  const SessionCamera camera = camera_of(request);
  validate_camera(camera.camera, camera.path);
  require_field(ipp::v1::PlanningMode_IsValid(request.mode()), "mode",
                "unknown value " + std::to_string(request.mode()));
  validate_finite_numbers(request, "");
  // The YAML's form is checked once it is parsed, which this limit comes
  // before.
  require_within_limit(
      request.config_yaml().size() <= limits.max_config_yaml_bytes, "config_yaml",
      std::to_string(request.config_yaml().size()) + " bytes, over the server limit of " +
          std::to_string(limits.max_config_yaml_bytes) + " (max_config_yaml_bytes)");
}

void require_create_session_within(const ipp::v1::CreateSessionRequest& request,
                                   const ServerLimits& limits) {
  // A target lies within the bounds, so within their extent too.
  require_extent_within(request.bounds(), limits.max_map_extent_m, "bounds");
  const SessionCamera camera = camera_of(request);
  require_camera_within(camera.camera, limits, camera.path);
}

}  // namespace ipp::service
