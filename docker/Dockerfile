# syntax=docker/dockerfile:1
# Vicinity's container image (docker/README.md). From the repository root:
#   docker build -f docker/Dockerfile -t vicinity .                 # the server (target runtime)
#   docker build -f docker/Dockerfile --target mpi -t vicinity-mpi .  # + Open MPI for `mpirun ... vicinity bake --mpi`
# (podman build the same.) Without a registry, `make image` builds this file with buildah on
# bases made by debootstrap (docker/debootstrap-base.sh), given as the two build arguments
# below, and `make test-image` (CI, after `make test`) runs the result (tests/image/). tests/integration/test_docker_packages.py
# (make test) checks the package lists: the build stage installs deps/apt-packages.txt through
# deps/install.sh and nothing else, the runtime stage installs exactly the packages
# docker/runtime-packages.sh derives from the built binary, and those belong to the list's.

# The two Debian 12 bases: the registry's images unless given (--build-arg).
ARG BASE_IMAGE=debian:12
ARG RUNTIME_BASE_IMAGE=debian:12-slim

# ---- build: the list's packages without its [test] ones, then `make build-server` (release binary + web/dist)
FROM ${BASE_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive VICINITY_DEPS_PROFILE=build
COPY deps/ /src/deps/
RUN /src/deps/install.sh && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# `make build-server` runs deps/install.sh again (a no-op now), npm ci + the Vite build, then
# CMake/Ninja for the `vicinity` binary alone: `make build`'s binary without its unit tests and
# benchmarks, which the image does not use. Build outputs a context might still carry (the
# legacy builder ignores Dockerfile.dockerignore; a host CMakeCache.txt would stop CMake) go first.
RUN rm -rf build web/node_modules web/dist web/src/gen && make build-server
# The runtime libraries: ldd of the binary, each library mapped to its package with dpkg -S.
RUN docker/runtime-packages.sh build/release/bin/vicinity > /runtime-packages.txt && cat /runtime-packages.txt

# ---- runtime: the shared libraries the binary links, the binary, the client; non-root
FROM ${RUNTIME_BASE_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /runtime-packages.txt /usr/share/vicinity/runtime-packages.txt
RUN apt-get update -qq \
 && xargs -a /usr/share/vicinity/runtime-packages.txt apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
# A fixed uid/gid, so bind-mounted /state can be chowned to it on the host (chown 10001:10001).
RUN groupadd --system --gid 10001 vicinity \
 && useradd --system --uid 10001 --gid 10001 --home-dir /home/vicinity --create-home --shell /usr/sbin/nologin vicinity \
 && mkdir -p /data /state \
 && chown vicinity:vicinity /state && chmod 0750 /state
COPY --from=build /src/build/release/bin/vicinity /usr/local/bin/vicinity
COPY --from=build /src/web/dist /usr/share/vicinity/web
COPY --chmod=0755 docker/entrypoint.sh /usr/local/bin/vicinity-entrypoint
COPY --chmod=0755 docker/healthcheck.sh /usr/local/bin/vicinity-healthcheck
# /data: particle files, mounted read-only (REST loads scenes only from here). /state: the bake
# job database (SQLite, WAL) and results; a new named volume takes this directory's owner.
VOLUME ["/data", "/state"]
USER 10001:10001
WORKDIR /home/vicinity
EXPOSE 8080
# GET /api/v1/health needs the token like every request; a 1M-particle scene loads in about a
# second, the start period leaves room for larger ones (raise it for 10^8 particles).
HEALTHCHECK --interval=30s --timeout=5s --start-period=120s --retries=3 CMD ["/usr/local/bin/vicinity-healthcheck"]
# The server takes SIGTERM (docker stop) itself: it finishes a render in flight and exits 0.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/vicinity-entrypoint"]
CMD ["serve"]

# ---- mpi: the runtime plus Open MPI's launcher, for `mpirun -np N vicinity bake --mpi SCENE -o OUT`.
# The binary and its MPI libraries come from the build stage as for runtime: once deps/apt-packages.txt
# has libopenmpi-dev (the MPI bake work), the build links libmpi and runtime-packages.sh lists
# libopenmpi3 with the rest. openmpi-bin must be in that list too (the test checks it).
FROM runtime AS mpi
USER root
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends openmpi-bin \
 && rm -rf /var/lib/apt/lists/*
USER 10001:10001
# A batch image: no server to check.
HEALTHCHECK NONE
CMD ["mpirun", "--version"]
