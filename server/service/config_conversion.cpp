#include "config_conversion.h"

#include <fmt/format.h>
#include <google/protobuf/descriptor.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "request_error.h"

namespace ipp::service {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

static_assert(static_cast<int>(planning::GainKind::kReconstruction) ==
              ipp::v1::GAIN_KIND_RECONSTRUCTION);
static_assert(static_cast<int>(planning::CostKind::kPathLength) == ipp::v1::COST_KIND_PATH_LENGTH);
static_assert(static_cast<int>(planning::ValueKind::kGlobalNormalization) ==
              ipp::v1::VALUE_KIND_GLOBAL_NORMALIZATION);

// Inclusive bounds of a numeric field.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

template <typename S>
using Member =
    std::variant<double S::*, int S::*, uint32_t S::*, bool S::*, planning::GainKind S::*,
                 planning::CostKind S::*, planning::ValueKind S::*>;

// One struct member bound to the proto field of the same name.
template <typename S>
struct Binding {
  const char* name;
  Member<S> member;
  Range range;
};

constexpr double kMaxLength = 1000.0;

const std::vector<Binding<map::MapConfig>>& map_bindings() {
  using C = map::MapConfig;
  static const std::vector<Binding<C>> bindings = {
      {"voxel_size_m", &C::voxel_size_m, {0.005, 5.0}},
      {"truncation_voxels", &C::truncation_voxels, {1, 64}},
      {"max_weight", &C::max_weight, {1e-6, 1e12}},
      {"unknown_weight_epsilon", &C::unknown_weight_epsilon, {0.0, 1.0}},
      {"free_space_carving", &C::free_space_carving, {}},
      {"octomap_enabled", &C::octomap_enabled, {}},
      {"surface_evidence_frames", &C::surface_evidence_frames, {0, 127}},
      {"distance_field_voxel_size_m", &C::distance_field_voxel_size_m, {0.005, 5.0}},
  };
  return bindings;
}

const std::vector<Binding<planning::PlannerConfig>>& planner_bindings() {
  using C = planning::PlannerConfig;
  static const std::vector<Binding<C>> bindings = {
      {"gain", &C::gain, {}},
      {"cost", &C::cost, {}},
      {"value", &C::value, {}},
      {"persistent_tree", &C::persistent_tree, {}},
      {"local_sampling", &C::local_sampling, {}},
      {"rewiring", &C::rewiring, {}},
      {"rescue_orphans", &C::rescue_orphans, {}},
      {"local_sampling_count", &C::local_sampling_count, {1, 1e6}},
      {"local_sampling_radius_m", &C::local_sampling_radius_m, {1e-3, kMaxLength}},
      {"update_radius_m", &C::update_radius_m, {0.0, kMaxLength}},
      {"max_edge_length_m", &C::max_edge_length_m, {1e-3, kMaxLength}},
      {"max_parent_candidates", &C::max_parent_candidates, {1, 1000}},
      {"collision_radius_m", &C::collision_radius_m, {0.0, 100.0}},
      {"collision_check_step_m", &C::collision_check_step_m, {1e-3, 10.0}},
      {"node_clearance_margin_m", &C::node_clearance_margin_m, {0.0, 10.0}},
      {"clearing_radius_m", &C::clearing_radius_m, {0.0, 100.0}},
      {"max_velocity_mps", &C::max_velocity_mps, {1e-3, 100.0}},
      {"max_acceleration_mps2", &C::max_acceleration_mps2, {1e-3, 100.0}},
      {"max_yaw_rate_radps", &C::max_yaw_rate_radps, {1e-3, 100.0}},
      {"linear_alpha", &C::linear_alpha, {0.0, 1e9}},
      {"exponential_lambda", &C::exponential_lambda, {0.0, 1e9}},
      {"min_impact_factor", &C::min_impact_factor, {0.0, 0.999}},
      {"ray_subsampling_factor", &C::ray_subsampling_factor, {1.0, 100.0}},
      {"yaw_sections", &C::yaw_sections, {1, 360}},
      {"confidence_weight_threshold", &C::confidence_weight_threshold, {0.0, 1e12}},
      {"max_tree_nodes", &C::max_tree_nodes, {1, 10'000'000}},
      {"trajectory_sample_period_s", &C::trajectory_sample_period_s, {1e-3, 10.0}},
      {"min_nodes_to_finish", &C::min_nodes_to_finish, {1, 10'000'000}},
      {"sample_attempts", &C::sample_attempts, {1, 1'000'000}},
      {"refresh_share", &C::refresh_share, {0.0, 1.0}},
      {"global_sampling_margin_m", &C::global_sampling_margin_m, {0.0, kMaxLength}},
      {"best_path_rechecks", &C::best_path_rechecks, {0, 1'000'000}},
      {"exponential_accumulated_cost", &C::exponential_accumulated_cost, {}},
      {"max_backtrack_poses", &C::max_backtrack_poses, {1, 100'000}},
  };
  return bindings;
}

const FieldDescriptor& field_of(const Message& message, const char* name) {
  const FieldDescriptor* field = message.GetDescriptor()->FindFieldByName(name);
  if (field == nullptr) throw std::logic_error(std::string("config binding without field ") + name);
  return *field;
}

void set_field(Message& m, const FieldDescriptor& f, double v) {
  m.GetReflection()->SetDouble(&m, &f, v);
}
void set_field(Message& m, const FieldDescriptor& f, int v) {
  m.GetReflection()->SetUInt32(&m, &f, static_cast<uint32_t>(v));
}
void set_field(Message& m, const FieldDescriptor& f, uint32_t v) {
  m.GetReflection()->SetUInt32(&m, &f, v);
}
void set_field(Message& m, const FieldDescriptor& f, bool v) {
  m.GetReflection()->SetBool(&m, &f, v);
}
template <typename E>
requires std::is_enum_v<E>
void set_field(Message& m, const FieldDescriptor& f, E v) {
  m.GetReflection()->SetEnumValue(&m, &f, static_cast<int>(v));
}

void get_field(const Message& m, const FieldDescriptor& f, double& v) {
  v = m.GetReflection()->GetDouble(m, &f);
}
void get_field(const Message& m, const FieldDescriptor& f, int& v) {
  v = static_cast<int>(m.GetReflection()->GetUInt32(m, &f));
}
void get_field(const Message& m, const FieldDescriptor& f, uint32_t& v) {
  v = m.GetReflection()->GetUInt32(m, &f);
}
void get_field(const Message& m, const FieldDescriptor& f, bool& v) {
  v = m.GetReflection()->GetBool(m, &f);
}
template <typename E>
requires std::is_enum_v<E>
void get_field(const Message& m, const FieldDescriptor& f, E& v) {
  v = static_cast<E>(m.GetReflection()->GetEnumValue(m, &f));
}

template <typename S>
void write_message(const S& config, const std::vector<Binding<S>>& bindings, Message& out) {
  for (const auto& binding : bindings) {
    const auto& field = field_of(out, binding.name);
    std::visit([&](auto member) { set_field(out, field, config.*member); }, binding.member);
  }
}

template <typename S>
S read_message(const Message& in, const std::vector<Binding<S>>& bindings) {
  S config;
  for (const auto& binding : bindings) {
    const auto& field = field_of(in, binding.name);
    if (!in.GetReflection()->HasField(in, &field)) continue;
    std::visit([&](auto member) { get_field(in, field, config.*member); }, binding.member);
  }
  return config;
}

template <typename S>
void validate_message(const Message& in, const std::vector<Binding<S>>& bindings,
                      const std::string& path) {
  const auto* reflection = in.GetReflection();
  for (const auto& binding : bindings) {
    const auto& field = field_of(in, binding.name);
    if (!reflection->HasField(in, &field)) continue;
    const std::string field_path = path + "." + binding.name;
    double value = 0.0;
    switch (field.cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        value = reflection->GetDouble(in, &field);
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        value = reflection->GetUInt32(in, &field);
        break;
      case FieldDescriptor::CPPTYPE_ENUM: {
        const int number = reflection->GetEnumValue(in, &field);
        require_field(number != 0 && field.enum_type()->FindValueByNumber(number) != nullptr,
                      field_path,
                      "must be one of the defined values, got " + std::to_string(number));
        continue;
      }
      default:
        continue;
    }
    require_field(std::isfinite(value), field_path, "must be finite");
    require_field(value >= binding.range.min && value <= binding.range.max, field_path,
                  "must be in [" + format_number(binding.range.min) + ", " +
                      format_number(binding.range.max) + "], got " + format_number(value));
  }
}

}  // namespace

std::string format_number(double v) {
  return fmt::format("{}", v);
}

ipp::v1::MapConfig to_proto(const map::MapConfig& config) {
  ipp::v1::MapConfig out;
  write_message(config, map_bindings(), out);
  return out;
}

ipp::v1::PlannerConfig to_proto(const planning::PlannerConfig& config) {
  ipp::v1::PlannerConfig out;
  write_message(config, planner_bindings(), out);
  return out;
}

map::MapConfig from_proto(const ipp::v1::MapConfig& config) {
  return read_message(config, map_bindings());
}

planning::PlannerConfig from_proto(const ipp::v1::PlannerConfig& config) {
  return read_message(config, planner_bindings());
}

void validate_map_config(const ipp::v1::MapConfig& config, const std::string& path) {
  validate_message(config, map_bindings(), path);
}

void validate_planner_config(const ipp::v1::PlannerConfig& config, const std::string& path) {
  validate_message(config, planner_bindings(), path);
}

int bound_map_config_fields() {
  return static_cast<int>(map_bindings().size());
}
int bound_planner_config_fields() {
  return static_cast<int>(planner_bindings().size());
}

}  // namespace ipp::service
