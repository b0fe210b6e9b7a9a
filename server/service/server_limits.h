#pragma once

#include <cstdint>

namespace ipp::service {

// Bounds on what clients may ask of the server; every one is configurable
// in the server's YAML (`limits:`).
struct ServerLimits {
  uint32_t max_sessions = 16;
  // Of those, the most one client (a name of auth.tokens_file; all clients
  // without tokens are one) may hold, so that one ground station cannot
  // take every session from the others; 0: max_sessions.
  uint32_t max_sessions_per_client = 0;
  // A session no call has reached for this long makes way for a new one of
  // its vehicle, and at max_sessions for anyone's (the one idle longest);
  // 0: never.
  double session_idle_expiry_s = 1800.0;
  // Threads serving calls: each call in progress takes one (the synchronous
  // API), a frame stream for as long as it is open, and gRPC keeps one
  // waiting for new calls, so that one fewer calls are served at once;
  // beyond, gRPC refuses calls with RESOURCE_EXHAUSTED.
  uint32_t max_server_threads = 256;
  uint32_t max_message_bytes = 32u << 20;
  // 3840 x 2160: as FLOAT32_M, the largest depth encoding, such a frame
  // fits in max_message_bytes.
  uint32_t max_image_pixels = 3840u * 2160u;
  uint32_t max_query_points = 1'000'000;
  // Longest side of a session's map bounds.
  double max_map_extent_m = 1000.0;
  double max_camera_range_m = 100.0;
  // The camera's range in map voxels: the planner's view of each viewpoint
  // spans a cube of twice as many a side, and each frame's rays as many
  // voxels.
  uint32_t max_range_voxels = 256;
  // Map blocks one frame may reach (the box around its view) and that one
  // session's map may hold; a frame over either is refused. The distance
  // field's blocks follow the map's, and its clearings around the body (a
  // frame adds them even when it measures nothing) are held to the same
  // count of their own: the field can hold up to twice as many blocks as
  // the map. A block (16^3 voxels) takes about 30 KB, a distance field's
  // 13 KB: these are 0.5 and 2 GB (and up to 1.7 GB for the field).
  uint32_t max_frame_blocks = 1u << 14;
  uint32_t max_map_blocks = 1u << 16;
  // Points of one trajectory segment, as the planner configuration implies.
  uint32_t max_trajectory_points = 100'000;
  // Frames of one session waiting for its map at once (unary calls and
  // streams together); more are refused with RESOURCE_EXHAUSTED.
  uint32_t max_pending_frames = 8;
  // GetStats, GetTree, QueryMap, NextTrajectory and export calls of one
  // session waiting for its map at once (while a budget, a frame, the real-time
  // worker or another call holds it); more are refused with
  // RESOURCE_EXHAUSTED. Each holds a server thread until it gets the map or
  // its client gives up, which a client that sets no deadline never does.
  uint32_t max_waiting_calls = 8;
  // Runs of consecutive sequence numbers a session remembers having
  // integrated (about 64 B each; a gap between runs is a frame yet to come):
  // beyond, the two lowest runs merge, and frames of the gap between them
  // count as duplicates.
  uint32_t max_sequence_intervals = 100'000;
  // Largest planning budget one lock-step NextTrajectory may ask for.
  uint32_t max_budget_expansions = 100'000;
  double max_budget_cpu_ms = 60'000.0;
  // Nodes of one session's planning tree (config.planner.max_tree_nodes at
  // most this): several hundred bytes each in memory, which a real-time
  // worker fills without any call, and GetTree answers them in one message.
  uint32_t max_tree_nodes = 100'000;
  // Gain evaluations NextTrajectory may spend on the best path
  // (config.planner.best_path_rechecks at most this), on top of its budget
  // and holding the session's map.
  uint32_t max_best_path_rechecks = 1'000;
  // Size of the pieces GetMesh and GetOccupancyMap stream.
  uint32_t file_chunk_bytes = 1u << 20;
  // GetMesh and GetOccupancyMap calls under way at once across the server,
  // each holding its whole file until it is streamed; more are refused with
  // UNAVAILABLE, to be retried.
  uint32_t max_concurrent_exports = 4;
  // Seconds one chunk of an export (file_chunk_bytes) may take to get through
  // to its client before the call is cancelled (and its slot and file
  // freed): a client that stops reading holds them no longer. Over a slow
  // link, smaller chunks get through in time.
  double export_stall_s = 60.0;
  // Seconds a StreamFrames call may go without a frame read or an
  // acknowledgement getting through before it is cancelled: each open
  // stream holds a server thread (max_server_threads), which a client that
  // keeps its connection but sends nothing, or reads no acknowledgement,
  // would otherwise hold for good. Well above a lock-step NextTrajectory's
  // longest budget, between whose frames a stream waits.
  double frame_stream_idle_s = 600.0;
  // StreamFrames calls one client may have open at once, each holding a
  // server thread: beyond, they are refused with UNAVAILABLE, so that a
  // client leaking streams cannot take every thread from the others.
  // 0: twice the sessions it may hold (a stream per session, and one more
  // for each while a lost link's stream lingers, up to the keepalive's 40 s).
  uint32_t max_frame_streams_per_client = 0;
  // Bytes of a CreateSession's config_yaml: parsed whole before any of it is
  // checked, a large document would take memory and time for nothing (the
  // longest configuration is a few KB).
  uint32_t max_config_yaml_bytes = 64u << 10;
};

// What a SensorFrame holds besides its depth pixels, at most (with a session
// id as long as the server accepts), and what a FileChunk holds besides its
// data: the largest frame and chunk must fit in max_message_bytes with it.
inline constexpr uint64_t kFrameEnvelopeBytes = 512;
inline constexpr uint64_t kFileChunkEnvelopeBytes = 32;
// Bytes of a FLOAT32_M pixel, the largest depth encoding.
inline constexpr uint64_t kMaxDepthPixelBytes = 4;
// The most a QueryMap answer's sample takes on the wire: a state, two
// doubles and a flag with their tags, and the sample's own tag and length.
inline constexpr uint64_t kVoxelSampleBytes = 24;
// The most a QueryMap request's point takes (three doubles with their tags,
// and the point's own tag and length), and the request besides its points
// (with a session id as long as the server accepts).
inline constexpr uint64_t kQueryPointBytes = 29;
// The most a GetTree answer's node takes on the wire.
inline constexpr uint64_t kMaxTreeNodeBytes = 96;
inline constexpr uint64_t kQueryEnvelopeBytes = 160;

}  // namespace ipp::service
