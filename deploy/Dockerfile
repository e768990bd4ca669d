# hairsimd container: build stage with the -dev packages of scripts/setup,
# runtime stage with only the shared libraries, Mesa EGL (llvmpipe, or the
# host GPU's EGL device) and the two binaries. Runs as a non-root user.
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build pkg-config git \
      libeigen3-dev \
      libgrpc++-dev libgrpc-dev protobuf-compiler-grpc protobuf-compiler libprotobuf-dev grpc-proto \
      libgtest-dev libgmock-dev libbenchmark-dev \
      libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri \
      libpng-dev libturbojpeg0-dev libssl-dev prometheus-cpp-dev libyaml-cpp-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# The image runs on machines other than the one building it: x86-64-v3
# (AVX2, every x86 server CPU since 2013-2017) chosen explicitly, not by
# the build machine; pass --build-arg X86_64_V3=OFF for older CPUs.
ARG X86_64_V3=ON
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHAIRSIM_BUILD_TESTS=OFF \
      -DHAIRSIM_BUILD_BENCH=OFF -DHAIRSIM_X86_64_V3=${X86_64_V3} \
    && cmake --build /build --target hairsimd hairctl

FROM debian:12 AS runtime
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 \
      libegl1 libopengl0 libegl-mesa0 libgl1-mesa-dri \
      libpng16-16 libturbojpeg0 libssl3 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
      libyaml-cpp0.7 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin hairsim
COPY --from=build /build/server/hairsimd /build/client/hairctl /usr/local/bin/
USER 10001
EXPOSE 50051
# HAIRSIM_POD (the pod's name, from the downward API) prefixes session ids.
# Kubernetes' args replace CMD and follow the ENTRYPOINT. Off loopback
# hairsimd serves only TLS: mount a certificate and key there.
ENTRYPOINT ["/usr/local/bin/hairsimd"]
CMD ["--listen", "0.0.0.0:50051", "--tls-cert", "/var/run/secrets/hairsim/tls/tls.crt", "--tls-key", "/var/run/secrets/hairsim/tls/tls.key"]
