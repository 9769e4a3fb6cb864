# laserkin: a multi-stage image. The build stage compiles the release binary; the runtime stage
# is debian:bookworm-slim with that one binary (the web viewer and Swagger UI are embedded in it),
# run as a non-root numeric user.
#
#   docker build -t laserkin .                        (a Docker host pulls the base images)
#   ../shared/container/podman build --format docker --network host -t laserkin .   (here)
#   docker run --rm -p 8080:8080 laserkin
#
# `--format docker` matters for podman: in its default OCI format it drops HEALTHCHECK.

# ---------------------------------------------------------------------------------------------
# What the dependency layer is built from: Cargo.lock and Cargo.toml without its [[bench]],
# [[test]] and [[example]] sections (they change what is built from the crate's own sources,
# never how a dependency compiles), plus the list of stub sources that manifest needs. The build
# stage copies only this, and podman and Docker cache a COPY by content: adding a benchmark or
# a test to Cargo.toml does not rebuild the dependencies.
FROM docker.io/library/rust:1.95-slim-bookworm AS manifest
WORKDIR /deps
COPY Cargo.toml Cargo.lock /src/
# Cargo refuses a manifest whose targets have no source, so every target the trimmed manifest
# names ([lib], [[bin]], explicit path or the default one, an explicit `build = "…"` script)
# gets a stub, as do src/main.rs and src/lib.rs.
RUN set -eu; \
    awk '/^[ \t]*\[/ { skip = ($0 ~ /^[ \t]*\[\[(bench|test|example)\]\]/) } !skip' /src/Cargo.toml > Cargo.toml; \
    cp /src/Cargo.lock Cargo.lock; \
    awk -F'"' ' \
      function flush() { \
        if (kind != "" && path == "" && name != "") { \
          dir = (kind == "bin") ? "src/bin" : (kind == "bench") ? "benches" : (kind == "test") ? "tests" : "examples"; \
          path = dir "/" name ".rs"; \
        } \
        if (kind != "" && path != "") print path; \
        kind = ""; name = ""; path = ""; \
      } \
      /^[ \t]*\[\[(bin|bench|test|example)\]\]/ { flush(); kind = $0; gsub(/[][ \t]/, "", kind); next } \
      /^[ \t]*\[lib\]/ { flush(); kind = "lib"; next } \
      /^[ \t]*\[package\]/ { flush(); pkg = 1; next } \
      /^[ \t]*\[/ { flush(); pkg = 0; next } \
      pkg && /^[ \t]*build[ \t]*=[ \t]*"/ { print $2 } \
      kind != "" && /^[ \t]*name[ \t]*=/ { name = $2 } \
      kind != "" && /^[ \t]*path[ \t]*=/ { path = $2 } \
      END { flush() }' Cargo.toml > stubs; \
    printf '%s\n' src/main.rs src/lib.rs >> stubs

# ---------------------------------------------------------------------------------------------
FROM docker.io/library/rust:1.95-slim-bookworm AS build
WORKDIR /build

# The image's binary does not need the debug info the bench profile keeps (`debug = 1`); leaving
# it out makes the build faster and the binary several times smaller.
ENV CARGO_PROFILE_RELEASE_DEBUG=0 \
    CARGO_PROFILE_RELEASE_STRIP=symbols \
    CARGO_TERM_COLOR=never \
    CARGO_INCREMENTAL=0

# 1. Dependencies, in their own layer, rebuilt only when the dependency manifest above changes.
#    The stubs and the crate's own artifacts are removed again, so nothing built from a stub can
#    outlive this layer.
COPY --from=manifest /deps/ ./
RUN set -eu; \
    while read -r f; do mkdir -p "$(dirname "$f")"; echo 'fn main() {}' > "$f"; done < stubs; \
    : > src/lib.rs; \
    cargo build --release --locked; \
    cargo clean --release --locked -p laserkin; \
    xargs rm -f < stubs; \
    rm -rf src stubs

# 2. The crate itself: a code change rebuilds only this layer. Touching the sources makes sure
#    cargo never takes a stub's fingerprint for the real code's.
COPY . .
RUN set -eu; \
    find src -name '*.rs' -exec touch {} +; \
    cargo build --release --locked --bin laserkin; \
    install -D -m 0755 target/release/laserkin /out/laserkin; \
    /out/laserkin --version

# ---------------------------------------------------------------------------------------------
FROM docker.io/library/debian:bookworm-slim AS runtime

# Only the binary. It makes no outbound connection, so it needs no CA bundle beyond the one the
# base image already has; it links only against glibc, which the base image has too.
COPY --from=build /out/laserkin /usr/local/bin/laserkin

# Listen on every interface inside the container (the binary's own default is 127.0.0.1:8080).
# `laserkin healthcheck` reads the same variable, so the health check follows an override.
ENV LASERKIN_ADDR=0.0.0.0:8080 \
    LASERKIN_LOG_FORMAT=text \
    RUST_LOG=info

# A numeric user, so that Kubernetes' runAsNonRoot can verify it without /etc/passwd.
USER 10001:10001
EXPOSE 8080

# The binary's own client (no curl in the image): GET /healthz, exit 0 on 200.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/laserkin", "healthcheck", "--timeout-ms", "2000"]

# Exec form: the binary is PID 1 and receives SIGTERM itself; it stops accepting connections,
# finishes in-flight requests, closes WebSockets with 1001 and exits 0.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/laserkin"]
CMD ["serve"]

LABEL org.opencontainers.image.title="laserkin" \
      org.opencontainers.image.description="Joint-motion planning service for a 6-DOF arm carrying a laser cutter" \
      org.opencontainers.image.licenses="MIT OR Apache-2.0"
