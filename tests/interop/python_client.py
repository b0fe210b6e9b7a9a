#!/usr/bin/python3
"""Interop: Debian's python3-grpcio, a second gRPC implementation, talks to
ipp-server: standard health check, server reflection and CreateSession.

Health and reflection messages are encoded by hand (their wire format is
tiny) so the test needs no generated code for them; the ipp.v1 messages come
from protoc --python_out."""
import argparse
import re
import subprocess
import sys


def varint(value):
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        out.append(byte | (0x80 if value else 0))
        if not value:
            return bytes(out)


def read_varint(data, pos):
    value, shift = 0, 0
    while True:
        byte = data[pos]
        pos += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if not byte & 0x80:
            return value, pos


def fields(data):
    """Yields (field number, wire type, value) of a protobuf message."""
    pos = 0
    while pos < len(data):
        key, pos = read_varint(data, pos)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, pos = read_varint(data, pos)
        elif wire == 2:
            length, pos = read_varint(data, pos)
            value, pos = data[pos:pos + length], pos + length
        else:
            raise ValueError(f"unexpected wire type {wire}")
        yield number, wire, value


def string_field(number, text):
    raw = text.encode()
    return varint(number << 3 | 2) + varint(len(raw)) + raw


def health_status(channel, service):
    check = channel.unary_unary("/grpc.health.v1.Health/Check")
    response = check(string_field(1, service), timeout=5)
    statuses = {0: "UNKNOWN", 1: "SERVING", 2: "NOT_SERVING", 3: "SERVICE_UNKNOWN"}
    for number, _, value in fields(response):
        if number == 1:
            return statuses[value]
    return "UNKNOWN"


def reflected_services(channel, method):
    call = channel.stream_stream(method)
    # ServerReflectionRequest.list_services is field 7.
    responses = call(iter([string_field(7, "*")]), timeout=5)
    names = []
    for response in responses:
        for number, _, value in fields(response):
            if number == 6:  # list_services_response
                for service_field, _, service in fields(value):
                    if service_field == 1:
                        names.extend(v.decode() for n, _, v in fields(service) if n == 1)
    return names


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--stubs", required=True)
    args = parser.parse_args()
    sys.path.insert(0, args.stubs)
    import grpc
    from ipp.v1 import session_pb2

    server = subprocess.Popen([args.server_binary, "--listen", "127.0.0.1:0"],
                              stderr=subprocess.PIPE, text=True)
    try:
        address = None
        for line in server.stderr:
            match = re.search(r"listening on (\S+)", line)
            if match:
                address = match.group(1)
                break
        assert address, "ipp-server did not report its port"
        channel = grpc.insecure_channel(address)

        assert health_status(channel, "") == "SERVING"
        assert health_status(channel, "ipp.v1.PlannerService") == "SERVING"

        services = reflected_services(
            channel, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo")
        assert "ipp.v1.PlannerService" in services, services
        assert "grpc.health.v1.Health" in services, services

        request = session_pb2.CreateSessionRequest(vehicle_id="python-mav", preset="exploration")
        request.bounds.min_m.z = 0.0
        request.bounds.max_m.x, request.bounds.max_m.y, request.bounds.max_m.z = 8.0, 8.0, 3.0
        create = channel.unary_unary(
            "/ipp.v1.PlannerService/CreateSession",
            request_serializer=session_pb2.CreateSessionRequest.SerializeToString,
            response_deserializer=session_pb2.Session.FromString)
        session = create(request, timeout=5)
        assert session.session_id, session
        assert session.config.planner.gain == 1, session.config.planner  # UNKNOWN_VOLUME

        request.vehicle_id = ""
        try:
            create(request, timeout=5)
            raise AssertionError("an empty vehicle_id was accepted")
        except grpc.RpcError as error:
            assert error.code() == grpc.StatusCode.INVALID_ARGUMENT, error
            assert error.details().startswith("vehicle_id"), error.details()
        print("interop: health, reflection and CreateSession OK via python grpcio", grpc.__version__)
    finally:
        server.terminate()
        server.wait(timeout=20)


if __name__ == "__main__":
    main()
