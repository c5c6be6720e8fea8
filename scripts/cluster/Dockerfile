# An image with the walker's command-line tool, for the Kubernetes Job in this folder:
#   docker build -f scripts/cluster/Dockerfile -t gae-explained-walker .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --features walker --bin walker

FROM debian:bookworm-slim
COPY --from=build /src/target/release/walker /usr/local/bin/walker
ENTRYPOINT []
