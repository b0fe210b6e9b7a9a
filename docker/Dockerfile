# The ipp image: ipp-server (the default command) and the ipp CLI with its
# MuJoCo simulator, built from this checkout on Debian 12. From the top of
# the checkout:
#   docker build -f docker/Dockerfile -t ipp:0.1.0 .

FROM debian:bookworm AS build
COPY scripts/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DIPP_BUILD_TESTS=OFF \
    && cmake --build /build --target ipp ipp-server \
    && cmake --install /build --prefix /opt/ipp --strip

FROM debian:bookworm-slim
COPY docker/runtime-packages /tmp/runtime-packages
RUN apt-get update \
    && grep -v '^#' /tmp/runtime-packages \
       | DEBIAN_FRONTEND=noninteractive xargs apt-get install -y --no-install-recommends \
    && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages
# A user without a login, whose home is the working directory: missions
# write their results there (mount a volume at /home/ipp/results).
RUN groupadd --system --gid 10001 ipp \
    && useradd --system --uid 10001 --gid 10001 --create-home --home-dir /home/ipp \
       --shell /usr/sbin/nologin ipp
COPY --from=build /opt/ipp /opt/ipp
ENV PATH=/opt/ipp/bin:$PATH
USER 10001
WORKDIR /home/ipp
EXPOSE 50051
# The CLI asks the server's grpc.health.v1 service, which turns NOT_SERVING
# while the server drains after SIGTERM.
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s \
    CMD ["ipp", "--server", "127.0.0.1:50051", "--timeout-s", "3", "health"]
CMD ["ipp-server", "--listen", "0.0.0.0:50051"]
