#!/usr/bin/python3
"""A vehicle client of ipp in Python: it explores a simulated room with the
planner's segments, the way a drone or ground station would talk to the
server, with stubs generated from proto/ipp/v1 (the README's section "The
contract" says how).

The room (8 x 8 x 3 m, a pillar in the middle) is rendered by ray casting in
numpy; each segment the server hands out is flown at once, with a depth frame
streamed from every second of it. The map's share of observed space, read
back with QueryMap, grows as it goes: the script fails otherwise.

  explore_room.py --stubs DIR --server HOST:PORT        a running server
  explore_room.py --stubs DIR --server-binary ipp-server  one of its own
"""
import argparse
import math
import re
import subprocess
import sys
import threading

import numpy as np

ROOM = np.array([8.0, 8.0, 3.0])
PILLAR_MIN, PILLAR_MAX = np.array([3.5, 3.5, 0.0]), np.array([4.5, 4.5, 3.0])
WIDTH, HEIGHT, FOCAL = 160, 120, 80.0  # 90 degrees across
MAX_RANGE_M = 5.0


def planar_depth(position, yaw):
    """Float32 planar depth of the room from a camera looking along body x."""
    u, v = np.meshgrid(np.arange(WIDTH) + 0.5, np.arange(HEIGHT) + 0.5)
    # Optical (x right, y down, z forward) to body (x forward, y left, z up),
    # then yawed into the world; z = 1 in the optical frame, so the distance
    # along these vectors is planar depth.
    right, down = (u - WIDTH / 2) / FOCAL, (v - HEIGHT / 2) / FOCAL
    c, s = math.cos(yaw), math.sin(yaw)
    rays = np.stack([c + s * right, s - c * right, -down], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # Leaving the room: the nearest wall ahead along each axis.
        to_walls = np.where(rays > 0, (ROOM - position) / rays, -position / rays)
        depth = np.nanmin(np.where(rays != 0, to_walls, np.inf), axis=-1)
        # Entering the pillar (slab test).
        near = np.minimum((PILLAR_MIN - position) / rays, (PILLAR_MAX - position) / rays)
        far = np.maximum((PILLAR_MIN - position) / rays, (PILLAR_MAX - position) / rays)
        enter, leave = np.nanmax(near, axis=-1), np.nanmin(far, axis=-1)
    depth = np.where((enter <= leave) & (enter > 0), np.minimum(depth, enter), depth)
    return depth.astype("<f4")


def start_server(binary):
    server = subprocess.Popen([binary, "--listen", "127.0.0.1:0"], stderr=subprocess.PIPE,
                              text=True)
    for line in server.stderr:
        match = re.search(r"listening on (\S+)", line)
        if match:
            # Read on, so that a server logging much never waits on the pipe.
            threading.Thread(target=server.stderr.read, daemon=True).start()
            return server, match.group(1)
    raise RuntimeError("ipp-server did not report its port")


def require(condition, problem):
    if not condition:
        raise SystemExit(f"explore_room: {problem}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--stubs", required=True, help="where protoc wrote the ipp/v1 modules")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--server", help="HOST:PORT of a running ipp-server")
    where.add_argument("--server-binary", help="start this ipp-server on a free loopback port")
    parser.add_argument("--segments", type=int, default=8)
    args = parser.parse_args()
    sys.path.insert(0, args.stubs)
    import grpc
    from ipp.v1 import (geometry_pb2, mapping_pb2, planner_service_pb2_grpc, planning_pb2,
                        sensing_pb2, session_pb2, stats_pb2)

    server, address = (None, args.server)
    if args.server_binary:
        server, address = start_server(args.server_binary)
    try:
        with grpc.insecure_channel(address) as channel:
            stub = planner_service_pb2_grpc.PlannerServiceStub(channel)
            request = session_pb2.CreateSessionRequest(
                vehicle_id="python-explorer", preset="exploration", seed=7,
                mode=session_pb2.PLANNING_MODE_LOCK_STEP)
            request.bounds.min_m.SetInParent()  # the origin, a corner of the room
            request.bounds.max_m.x, request.bounds.max_m.y, request.bounds.max_m.z = ROOM
            request.camera.intrinsics.width_px, request.camera.intrinsics.height_px = WIDTH, HEIGHT
            request.camera.intrinsics.fx_px = request.camera.intrinsics.fy_px = FOCAL
            request.camera.intrinsics.cx_px, request.camera.intrinsics.cy_px = WIDTH / 2, HEIGHT / 2
            request.camera.min_range_m, request.camera.max_range_m = 0.1, MAX_RANGE_M
            session = stub.CreateSession(request, timeout=10)
            print(f"session {session.session_id} on {address}")

            # Points a voxel inside the room, to ask the map what it has seen.
            grid = [geometry_pb2.Vector3(x=x, y=y, z=z) for x in np.arange(0.25, 8, 0.5)
                    for y in np.arange(0.25, 8, 0.5) for z in np.arange(0.25, 3, 0.5)]

            def observed_share():
                samples = stub.QueryMap(mapping_pb2.QueryMapRequest(
                    session_id=session.session_id, points_m=grid), timeout=10).samples
                return sum(s.state != mapping_pb2.VOXEL_STATE_UNKNOWN for s in samples) / len(grid)

            frames = []

            def frame_at(position, yaw, time_s):
                frame = sensing_pb2.SensorFrame(session_id=session.session_id,
                                                sequence_number=len(frames) + 1, timestamp_s=time_s)
                frame.body_pose.position_m.x, frame.body_pose.position_m.y, \
                    frame.body_pose.position_m.z = position
                frame.body_pose.orientation.w = math.cos(yaw / 2)
                frame.body_pose.orientation.z = math.sin(yaw / 2)
                frame.depth.width_px, frame.depth.height_px = WIDTH, HEIGHT
                frame.depth.encoding = sensing_pb2.DEPTH_ENCODING_FLOAT32_M
                frame.depth.data = planar_depth(np.array(position), yaw).tobytes()
                frames.append(frame)
                return frame

            def stream(batch):
                """Streams frames; the server acknowledges each in order."""
                acks = list(stub.StreamFrames(iter(batch), timeout=60))
                require([a.sequence_number for a in acks] == [f.sequence_number for f in batch],
                        f"acks out of order: {acks}")
                for ack in acks:
                    require(ack.outcome == sensing_pb2.FRAME_OUTCOME_INTEGRATED, f"refused: {ack}")

            position, yaw, clock_s = (2.0, 2.0, 1.5), 0.0, 0.0
            stream([frame_at(position, yaw, clock_s)])
            shares = [observed_share()]
            print(f"first frame: observed {100 * shares[0]:.1f} %")
            for segment in range(args.segments):
                answer = stub.NextTrajectory(planning_pb2.NextTrajectoryRequest(
                    session_id=session.session_id, request_number=segment + 1,
                    budget=planning_pb2.PlanningBudget(expansions=200)), timeout=60)
                if answer.reason == planning_pb2.SEGMENT_REASON_FINISHED:
                    break
                # Flown at once: a frame from each second it enters, and from its end.
                points = answer.points
                seen = [b for a, b in zip(points, points[1:-1])
                        if math.floor(b.time_from_start_s) > math.floor(a.time_from_start_s)]
                batch = []
                for point in seen + [points[-1]]:
                    position = (point.position_m.x, point.position_m.y, point.position_m.z)
                    yaw = point.yaw_rad
                    batch.append(frame_at(position, yaw, clock_s + point.time_from_start_s))
                stream(batch)
                clock_s += answer.points[-1].time_from_start_s
                shares.append(observed_share())
                print(f"segment {segment + 1}: {len(answer.points)} points, "
                      f"{planning_pb2.SegmentReason.Name(answer.reason)}, gain {answer.gain:.0f}, "
                      f"{len(batch)} frames, observed {100 * shares[-1]:.1f} %")

            stats = stub.GetStats(stats_pb2.GetStatsRequest(session_id=session.session_id),
                                  timeout=10)
            print(f"{stats.frames_integrated} frames integrated, {stats.map_blocks} map blocks")
            require(stats.frames_integrated == len(frames), f"frames lost: {stats}")
            require(shares[-1] > shares[0] + 0.1, f"the observed share did not grow: {shares}")
            stub.DeleteSession(session_pb2.DeleteSessionRequest(session_id=session.session_id),
                               timeout=10)
    finally:
        if server:
            server.terminate()
            server.wait(timeout=20)


if __name__ == "__main__":
    main()
