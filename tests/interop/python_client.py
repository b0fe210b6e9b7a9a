#!/usr/bin/python3
"""Interop: Debian's python3-grpcio, a second gRPC implementation, talks to
ipp-server: standard health check, server reflection (the services and the
files describing them) and CreateSession, also with bytes that are not a
valid request.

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


def reflection_answers(channel, method, request_field, value, answer_field):
    """Asks server reflection one question (a ServerReflectionRequest field)
    and yields the answers (that field of each response)."""
    call = channel.stream_stream(method)
    for response in call(iter([string_field(request_field, value)]), timeout=5):
        for number, _, answer in fields(response):
            if number == answer_field:
                yield answer


def repeated_names(message, field):
    """The name (field 1) of each message in a repeated field."""
    return [v.decode() for n, _, item in fields(message) if n == field
            for number, _, v in fields(item) if number == 1]


def reflected_services(channel, method):
    # list_services (field 7), answered in list_services_response (6).
    return [name for answer in reflection_answers(channel, method, 7, "*", 6)
            for name in repeated_names(answer, 1)]


def reflected_files(channel, method, symbol):
    """The names of the .proto files reflection sends for a symbol."""
    # file_containing_symbol (field 4), answered in file_descriptor_response
    # (4), which holds serialized FileDescriptorProtos.
    return [name for answer in reflection_answers(channel, method, 4, symbol, 4)
            for name in repeated_names(answer, 1)]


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
        # What grpcurl needs to call the service without the .proto files.
        files = reflected_files(
            channel, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
            "ipp.v1.PlannerService")
        assert "ipp/v1/planner_service.proto" in files, files
        assert "ipp/v1/session.proto" in files, files
        files = reflected_files(
            channel, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
            "grpc.health.v1.Health")
        assert "grpc/health/v1/health.proto" in files, files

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
        # A client free to send any bytes: a vehicle_id that is not UTF-8.
        raw_create = channel.unary_unary("/ipp.v1.PlannerService/CreateSession")
        try:
            raw_create(b"\x0a\x02\xc3\x28", timeout=5)
            raise AssertionError("a vehicle_id not UTF-8 was accepted")
        except grpc.RpcError as error:
            assert error.code() == grpc.StatusCode.INVALID_ARGUMENT, error
            assert error.details() == "vehicle_id: not valid UTF-8", error.details()
        print("interop: health, reflection and CreateSession OK via python grpcio", grpc.__version__)
    finally:
        server.terminate()
        server.wait(timeout=20)


if __name__ == "__main__":
    main()
