#include "map/mesh_layer.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <map>
#include <utility>

#include "map/ply_writer.h"
#include "map/tsdf_integrator.h"
#include "support/analytic_scene.h"

namespace ipp::map {
namespace {

TEST(MeshLayer, VerticesLieWithinHalfAVoxelOfTheSurface) {
  const auto scene = testing::room_scene();
  MapConfig config;
  TsdfLayer tsdf(config);
  MeshLayer mesh(tsdf);
  TsdfIntegrator integrator;
  for (const auto& pose : testing::room_viewpoints(12)) {
    mesh.mark_changed(
        integrator.integrate(scene.render(testing::test_camera(), pose), tsdf).updated_blocks);
  }
  EXPECT_GT(mesh.update(), 0u);
  const Mesh result = mesh.assemble();
  ASSERT_GT(result.triangle_count(), 1000u);
  int within = 0;
  for (const auto& vertex : result.vertices) {
    if (scene.surface_distance(vertex.cast<double>()) <= 0.5 * config.voxel_size_m) ++within;
  }
  EXPECT_GE(static_cast<double>(within) / result.vertices.size(), 0.99);
}

TEST(MeshLayer, NormalsPointTowardsFreeSpace) {
  testing::AnalyticScene scene;
  scene.add(testing::make_box({2.0, -5, -5}, {2.5, 5, 5}));
  TsdfLayer tsdf(MapConfig{});
  MeshLayer mesh(tsdf);
  mesh.mark_changed(
      TsdfIntegrator()
          .integrate(scene.render(testing::test_camera(), testing::look_at({0, 0, 0}, {1, 0, 0})),
                     tsdf)
          .updated_blocks);
  mesh.update();
  const Mesh result = mesh.assemble();
  ASSERT_GT(result.triangle_count(), 100u);
  int facing_camera = 0;
  for (std::size_t i = 0; i < result.vertices.size(); i += 3) {
    const Eigen::Vector3f normal = (result.vertices[i + 1] - result.vertices[i])
                                       .cross(result.vertices[i + 2] - result.vertices[i]);
    if (normal.x() < 0) ++facing_camera;
  }
  EXPECT_GE(facing_camera, static_cast<int>(0.99 * result.triangle_count()));
}

TEST(MeshLayer, OnlyChangedBlocksAreRemeshedAndResultsAreStable) {
  const auto scene = testing::room_scene();
  TsdfLayer tsdf(MapConfig{});
  MeshLayer mesh(tsdf);
  const auto poses = testing::room_viewpoints(4);
  mesh.mark_changed(TsdfIntegrator()
                        .integrate(scene.render(testing::test_camera(), poses[0]), tsdf)
                        .updated_blocks);
  const std::size_t first = mesh.update();
  EXPECT_GT(first, 0u);
  const auto before = mesh.assemble().vertices;
  EXPECT_EQ(mesh.update(), 0u) << "nothing changed";
  EXPECT_EQ(mesh.assemble().vertices, before);
}

// As exports mesh: the job taken, frames integrated meanwhile, the job run
// and stored.
TEST(MeshLayer, AJobMeshesTheMapAsItWasTakenAndLeavesLaterChangesMarked) {
  const auto scene = testing::room_scene();
  const auto poses = testing::room_viewpoints(8);
  TsdfLayer live(MapConfig{});
  TsdfLayer as_taken(MapConfig{});
  MeshLayer mesh(live);
  MeshLayer reference(as_taken);
  TsdfIntegrator integrator;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto frame = scene.render(testing::test_camera(), poses[i]);
    mesh.mark_changed(integrator.integrate(frame, live).updated_blocks);
    reference.mark_changed(integrator.integrate(frame, as_taken).updated_blocks);
  }
  MeshJob job = mesh.take_job();
  ASSERT_FALSE(job.blocks.empty());
  for (std::size_t i = 4; i < poses.size(); ++i) {
    mesh.mark_changed(
        integrator.integrate(scene.render(testing::test_camera(), poses[i]), live).updated_blocks);
  }
  MeshLayer::run(job);
  ASSERT_EQ(job.meshes.size(), job.blocks.size());
  mesh.store(std::move(job));
  reference.update();
  const auto taken = mesh.assemble().vertices;
  EXPECT_GT(taken.size(), 3000u);
  EXPECT_EQ(taken, reference.assemble().vertices) << "the map as it was when the job was taken";

  EXPECT_GT(mesh.update(), 0u) << "the blocks the later frames changed are still marked";
  MeshLayer fresh(live);
  fresh.mark_changed(live.block_indices());
  fresh.update();
  EXPECT_EQ(mesh.assemble().vertices, fresh.assemble().vertices);
  EXPECT_NE(mesh.assemble().vertices, taken);
}

// As an export its client gave up on: the run stops at its first question
// after a batch, keeps what it meshed, and the next update meshes the rest.
TEST(MeshLayer, AStoppedRunKeepsWhatItMeshedAndLeavesTheRestMarked) {
  const auto scene = testing::room_scene();
  TsdfLayer tsdf(MapConfig{});
  MeshLayer mesh(tsdf);
  TsdfIntegrator integrator;
  for (const auto& pose : testing::room_viewpoints(8)) {
    mesh.mark_changed(
        integrator.integrate(scene.render(testing::test_camera(), pose), tsdf).updated_blocks);
  }
  MeshJob job = mesh.take_job();
  ASSERT_GT(job.blocks.size(), 2 * kBlocksBetweenStopChecks);
  int questions = 0;
  MeshLayer::run(job, [&questions] { return ++questions > 1; });
  EXPECT_EQ(questions, 2);
  EXPECT_EQ(job.meshes.size(), kBlocksBetweenStopChecks);
  EXPECT_FALSE(job.complete());
  const std::size_t taken = job.blocks.size();
  mesh.store(std::move(job));
  EXPECT_EQ(mesh.update(), taken - kBlocksBetweenStopChecks);

  MeshLayer whole(tsdf);
  whole.mark_changed(tsdf.block_indices());
  whole.update();
  EXPECT_GT(whole.triangle_count(), 1000u);
  EXPECT_EQ(mesh.assemble().vertices, whole.assemble().vertices);
}

// Edges (by their end points' exact positions, as the PLY writer merges
// vertices) and the faces that share each.
std::map<std::pair<std::array<float, 3>, std::array<float, 3>>, int> edge_uses(const Mesh& mesh) {
  std::map<std::pair<std::array<float, 3>, std::array<float, 3>>, int> uses;
  const auto key = [](const Eigen::Vector3f& v) {
    return std::array<float, 3>{v.x(), v.y(), v.z()};
  };
  for (std::size_t i = 0; i < mesh.vertices.size(); i += 3) {
    for (int e = 0; e < 3; ++e) {
      auto a = key(mesh.vertices[i + e]);
      auto b = key(mesh.vertices[i + (e + 1) % 3]);
      if (b < a) std::swap(a, b);
      ++uses[{a, b}];
    }
  }
  return uses;
}

TEST(MeshLayer, NeighbouringTrianglesShareTheirVerticesExactly) {
  // A wall seen at a slant: each edge of the mesh inside the part in view
  // has a triangle on either side, which only crossings equal to the bit
  // let the PLY writer, and viewers, join.
  testing::AnalyticScene scene;
  scene.add(testing::make_box({2.0, -5, -5}, {2.5, 5, 5}));
  TsdfLayer tsdf(MapConfig{});
  MeshLayer mesh(tsdf);
  mesh.mark_changed(TsdfIntegrator()
                        .integrate(scene.render(testing::test_camera(),
                                                testing::look_at({0, 0, 0}, {1, 0.4, 0.3})),
                                   tsdf)
                        .updated_blocks);
  mesh.update();
  const Mesh result = mesh.assemble();
  ASSERT_GT(result.triangle_count(), 1000u);
  std::size_t open = 0;
  std::size_t crowded = 0;
  const auto uses = edge_uses(result);
  for (const auto& [edge, count] : uses) {
    open += count == 1;
    crowded += count > 2;
  }
  EXPECT_EQ(crowded, 0u);
  // The rim of the part in view, 476 of the 26758 edges; with crossings
  // that depended on the order of their corners, 2682.
  EXPECT_LT(open, uses.size() / 30);
}

TEST(PlyWriter, WritesAParseableBinaryFile) {
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::string ply = to_binary_ply(mesh);
  const auto header_end = ply.find("end_header\n");
  ASSERT_NE(header_end, std::string::npos);
  const std::string header = ply.substr(0, header_end);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex 4\n"), std::string::npos) << "shared vertices merged";
  EXPECT_NE(header.find("element face 2\n"), std::string::npos);
  const std::size_t body = header_end + std::strlen("end_header\n");
  EXPECT_EQ(ply.size() - body, 4u * 12 + 2u * 13);
  // The second face references the merged vertices 1, 3 and 2.
  int32_t indices[3];
  std::memcpy(indices, ply.data() + body + 4 * 12 + 13 + 1, 12);
  EXPECT_EQ(indices[0], 1);
  EXPECT_EQ(indices[1], 3);
  EXPECT_EQ(indices[2], 2);
}

}  // namespace
}  // namespace ipp::map
