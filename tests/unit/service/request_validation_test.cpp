#include "service/request_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "service/camera_defaults.h"
#include "service/request_error.h"

namespace ipp::service {
namespace {

struct Failure {
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string message;
};

Failure failure_of(const std::function<void()>& check) {
  try {
    check();
  } catch (const RequestError& e) {
    return {e.code(), e.what()};
  }
  return {};
}

ipp::v1::CreateSessionRequest valid_request() {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id("mav-1");
  auto* bounds = request.mutable_bounds();
  bounds->mutable_min_m()->set_x(-5);
  bounds->mutable_min_m()->set_y(-5);
  bounds->mutable_min_m()->set_z(0);
  bounds->mutable_max_m()->set_x(5);
  bounds->mutable_max_m()->set_y(5);
  bounds->mutable_max_m()->set_z(3);
  *request.mutable_camera() = default_camera();
  return request;
}

// Asserts that `mutate`d valid request fails with `code`, naming `field`.
void expect_rejected(const std::function<void(ipp::v1::CreateSessionRequest&)>& mutate,
                     grpc::StatusCode code, const std::string& field) {
  auto request = valid_request();
  mutate(request);
  // In CreateSession's order: the form of all, then the limits.
  const auto failure = failure_of([&] {
    validate_create_session(request, ServerLimits{});
    require_create_session_within(request, ServerLimits{});
  });
  EXPECT_EQ(failure.code, code) << failure.message;
  EXPECT_EQ(failure.message.rfind(field, 0), 0u)
      << "'" << failure.message << "' should start with " << field;
}

constexpr auto kInvalid = grpc::StatusCode::INVALID_ARGUMENT;
// Over a limit of the server's configuration.
constexpr auto kOverLimit = grpc::StatusCode::RESOURCE_EXHAUSTED;

TEST(RequestError, AStatusMessageIsCutToItsBoundBetweenCharacters) {
  const auto message = [](const std::string& text) {
    return RequestError(grpc::StatusCode::INVALID_ARGUMENT, text).status().error_message();
  };
  EXPECT_EQ(message("short"), "short");
  const std::string at_bound(kMaxStatusMessageBytes, 'a');
  EXPECT_EQ(message(at_bound), at_bound);
  EXPECT_EQ(message(at_bound + "b"), at_bound + "... (1025 bytes in all)");
  // Characters of two, three and four bytes from an offset that puts the
  // bound within one: the cut falls before it.
  for (const std::string character : {"\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x9a\x81"}) {
    std::string text = "x";
    while (text.size() < 2000) text += character;
    const std::size_t whole =
        1 + (kMaxStatusMessageBytes - 1) / character.size() * character.size();
    const std::string cut = message(text);
    EXPECT_EQ(cut, text.substr(0, whole) + "... (" + std::to_string(text.size()) + " bytes in all)")
        << character.size() << "-byte characters";
    EXPECT_LE(cut.size(), kLongestStatusMessageBytes);
  }
}

TEST(RequestValidation, AcceptsAValidRequest) {
  EXPECT_EQ(failure_of([] { validate_create_session(valid_request(), ServerLimits{}); }).code,
            grpc::StatusCode::OK);
}

TEST(RequestValidation, VehicleId) {
  expect_rejected([](auto& r) { r.clear_vehicle_id(); }, kInvalid, "vehicle_id: required");
  expect_rejected([](auto& r) { r.set_vehicle_id(std::string(129, 'a')); }, kInvalid,
                  "vehicle_id: longer");
  expect_rejected([](auto& r) { r.set_vehicle_id("mav\n1"); }, kInvalid, "vehicle_id: may hold");
}

TEST(RequestValidation, Bounds) {
  expect_rejected([](auto& r) { r.clear_bounds(); }, kInvalid, "bounds: required");
  expect_rejected([](auto& r) { r.mutable_bounds()->clear_max_m(); }, kInvalid,
                  "bounds.max_m: required");
  expect_rejected([](auto& r) { r.mutable_bounds()->mutable_max_m()->set_z(0); }, kInvalid,
                  "bounds: max_m.z must be greater than min_m.z");
  expect_rejected([](auto& r) { r.mutable_bounds()->mutable_max_m()->set_x(-6); }, kInvalid,
                  "bounds: max_m.x");
  expect_rejected([](auto& r) { r.mutable_bounds()->mutable_min_m()->set_y(NAN); }, kInvalid,
                  "bounds.min_m.y: must be finite");
  expect_rejected([](auto& r) { r.mutable_bounds()->mutable_max_m()->set_x(INFINITY); }, kInvalid,
                  "bounds.max_m.x: must be finite");
  expect_rejected([](auto& r) { r.mutable_bounds()->mutable_max_m()->set_x(5000); }, kOverLimit,
                  "bounds: extent along x exceeds");
  // Malformed on one axis and over the limit on another: malformed first.
  expect_rejected(
      [](auto& r) {
        r.mutable_bounds()->mutable_max_m()->set_x(5000);
        r.mutable_bounds()->mutable_max_m()->set_z(-5);
      },
      kInvalid, "bounds: max_m.z must be greater than min_m.z");
  expect_rejected(
      [](auto& r) {
        r.mutable_bounds()->mutable_min_m()->set_x(2e6);
        r.mutable_bounds()->mutable_max_m()->set_x(2e6 + 10);
      },
      kInvalid, "bounds: must lie within 1e6 m of the origin");
}

TEST(RequestValidation, Target) {
  expect_rejected([](auto& r) { r.mutable_target()->mutable_min_m()->set_x(1); }, kInvalid,
                  "target.max_m: required");
  expect_rejected(
      [](auto& r) {
        *r.mutable_target() = r.bounds();
        r.mutable_target()->mutable_max_m()->set_x(9);
      },
      kInvalid, "target: must lie within bounds");
}

TEST(RequestValidation, Camera) {
  expect_rejected([](auto& r) { r.mutable_camera()->clear_intrinsics(); }, kInvalid,
                  "camera.intrinsics: required");
  expect_rejected([](auto& r) { r.mutable_camera()->mutable_intrinsics()->set_width_px(0); },
                  kInvalid, "camera.intrinsics.width_px: must be > 0");
  expect_rejected([](auto& r) { r.mutable_camera()->mutable_intrinsics()->set_fx_px(-1); },
                  kInvalid, "camera.intrinsics.fx_px: must be > 0");
  expect_rejected([](auto& r) { r.mutable_camera()->mutable_intrinsics()->set_fy_px(NAN); },
                  kInvalid, "camera.intrinsics.fy_px: must be finite");
  expect_rejected([](auto& r) { r.mutable_camera()->mutable_intrinsics()->set_cx_px(700); },
                  kInvalid, "camera.intrinsics.cx_px: must lie within");
  expect_rejected([](auto& r) { r.mutable_camera()->set_max_range_m(0.05); }, kInvalid,
                  "camera.max_range_m: must be greater than min_range_m");
  expect_rejected([](auto& r) { r.mutable_camera()->set_min_range_m(-1); }, kInvalid,
                  "camera.min_range_m: must be >= 0");
  expect_rejected([](auto& r) { r.mutable_camera()->set_max_range_m(1000); }, kOverLimit,
                  "camera.max_range_m: exceeds the server limit of 100 m");
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_body_to_camera()->mutable_orientation()->set_w(2);
      },
      kInvalid, "camera.body_to_camera.orientation: must be a unit quaternion");
  expect_rejected(
      [](auto& r) { r.mutable_camera()->mutable_body_to_camera()->clear_orientation(); }, kInvalid,
      "camera.body_to_camera.orientation: required");
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_body_to_camera()->mutable_position_m()->set_z(-1e12);
      },
      kInvalid, "camera.body_to_camera.position_m: must lie within 1e6 m of the origin");
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_body_to_camera()->mutable_position_m()->set_z(-1e3);
      },
      kOverLimit, "camera.body_to_camera.position_m: lies farther from the body");
  // Malformed and over the limit: malformed is what the client must fix first.
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_body_to_camera()->mutable_position_m()->set_z(-1e3);
        r.mutable_camera()->set_min_range_m(-1.0);
      },
      kInvalid, "camera.min_range_m: must be >= 0");
}

TEST(RequestValidation, ImageSizeBeyondTheLimitIsResourceExhausted) {
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_intrinsics()->set_width_px(100000);
        r.mutable_camera()->mutable_intrinsics()->set_height_px(100000);
      },
      grpc::StatusCode::RESOURCE_EXHAUSTED, "camera.intrinsics: ");
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_intrinsics()->set_width_px(100000);
        r.mutable_camera()->mutable_intrinsics()->set_height_px(100000);
        r.mutable_camera()->mutable_intrinsics()->set_fx_px(0);
      },
      kInvalid, "camera.intrinsics.fx_px: must be > 0");
}

// A request malformed in one field and over a limit in another is told what
// to fix: a limit says that it may pass later.
TEST(RequestValidation, MalformedFieldsComeBeforeLimitsInOthers) {
  expect_rejected(
      [](auto& r) {
        r.set_config_yaml(std::string(ServerLimits{}.max_config_yaml_bytes + 1, '#'));
        r.clear_bounds();
      },
      kInvalid, "bounds: required");
  expect_rejected(
      [](auto& r) {
        r.mutable_bounds()->mutable_max_m()->set_x(5000);
        r.mutable_camera()->set_max_range_m(0.05);
      },
      kInvalid, "camera.max_range_m: must be greater than min_range_m");
  expect_rejected(
      [](auto& r) {
        r.mutable_camera()->mutable_intrinsics()->set_width_px(100000);
        r.mutable_camera()->mutable_intrinsics()->set_height_px(100000);
        r.mutable_camera()->set_min_range_m(-1);
      },
      kInvalid, "camera.min_range_m: must be >= 0");
  expect_rejected(
      [](auto& r) {
        r.set_config_yaml(std::string(ServerLimits{}.max_config_yaml_bytes + 1, '#'));
        r.set_mode(static_cast<ipp::v1::PlanningMode>(7));
      },
      kInvalid, "mode: unknown value 7");
}

TEST(RequestValidation, Mode) {
  expect_rejected([](auto& r) { r.set_mode(static_cast<ipp::v1::PlanningMode>(7)); }, kInvalid,
                  "mode: unknown value 7");
}

TEST(RequestValidation, SessionId) {
  EXPECT_EQ(failure_of([] { validate_session_id("", "session_id"); }).message,
            "session_id: required");
  EXPECT_EQ(failure_of([] { validate_session_id("s/../x", "session_id"); }).code, kInvalid);
  EXPECT_EQ(failure_of([] { validate_session_id("s-0123abcd", "session_id"); }).code,
            grpc::StatusCode::OK);
}

TEST(RequestValidation, FiniteNumbersAreCheckedInRepeatedAndNestedFields) {
  ipp::v1::Pose pose;
  pose.mutable_orientation()->set_w(1);
  pose.mutable_position_m()->set_z(-INFINITY);
  EXPECT_EQ(failure_of([&] { validate_pose(pose, "body_pose"); }).message,
            "body_pose.position_m.z: must be finite");
}

TEST(RequestValidation, APoseLiesWithinAMillionMetresOfTheOrigin) {
  ipp::v1::Pose pose;
  pose.mutable_orientation()->set_w(1);
  pose.mutable_position_m()->set_y(-1e6);
  EXPECT_EQ(failure_of([&] { validate_pose(pose, "body_pose"); }).code, grpc::StatusCode::OK);
  pose.mutable_position_m()->set_y(-1.5e6);
  EXPECT_EQ(failure_of([&] { validate_pose(pose, "body_pose"); }).message,
            "body_pose.position_m: must lie within 1e6 m of the origin (a local frame)");
}

TEST(RequestValidation, QuaternionNormTolerance) {
  ipp::v1::Quaternion q;
  q.set_w(1.0005);
  EXPECT_EQ(failure_of([&] { validate_quaternion(q, "q"); }).code, grpc::StatusCode::OK);
  q.set_w(0.99);
  EXPECT_EQ(failure_of([&] { validate_quaternion(q, "q"); }).code, kInvalid);
  q.set_w(0);
  EXPECT_EQ(failure_of([&] { validate_quaternion(q, "q"); }).code, kInvalid);
}

}  // namespace
}  // namespace ipp::service
