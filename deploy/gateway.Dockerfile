# The salon's gateway: the page and the Connect/gRPC-Web gateway (Node 20).
# Build from the repository root:
#   docker build -f deploy/gateway.Dockerfile -t hairsim/hairsim-gateway:0.1.0 .
# Node 20 from the official Debian 12 based image (Debian's own nodejs is
# 18); protoc from Debian for the generated code. The bundle holds every
# npm dependency, so the runtime stage has no node_modules.
FROM node:20-bookworm-slim AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update && apt-get install -y --no-install-recommends protobuf-compiler \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY proto proto
COPY client/web/package.json client/web/package-lock.json client/web/
RUN cd client/web && npm ci --no-audit --no-fund
COPY client/web client/web
RUN node client/web/build.mjs /out

FROM node:20-bookworm-slim AS runtime
RUN useradd --system --uid 10002 --home-dir /nonexistent --shell /usr/sbin/nologin gateway
COPY --from=build /out/gateway.js /out/gateway.js.map /app/
COPY --from=build /out/www /app/www
USER 10002
EXPOSE 8443
# Kubernetes' args replace CMD and follow the ENTRYPOINT.
ENTRYPOINT ["node", "--enable-source-maps", "/app/gateway.js"]
CMD ["--listen", "0.0.0.0:8443", "--upstream", "https://hairsim-router:50051", "--upstream-ca", "/var/run/secrets/hairsim/router-ca/ca.crt", "--tls-cert", "/var/run/secrets/hairsim/gateway/tls.crt", "--tls-key", "/var/run/secrets/hairsim/gateway/tls.key"]
