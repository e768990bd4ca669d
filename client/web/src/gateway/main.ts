// hairsim-gateway: serves the salon page and the Connect and gRPC-Web
// protocols to browsers, and forwards every call to hairsimd over gRPC.
// Prints "listening on URL (port N)" once it serves.
import { readFileSync } from "node:fs";
import http from "node:http";
import http2 from "node:http2";
import type { AddressInfo } from "node:net";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { Code, ConnectError, createClient, type Transport } from "@connectrpc/connect";
import { connectNodeAdapter, createGrpcTransport } from "@connectrpc/connect-node";
import { HairSimulation } from "../../gen/hairsim/v1/hairsim_pb.js";
import { parseFlags, usage, type GatewayFlags } from "./flags.js";
import { forwardingService } from "./forward.js";
import { staticHandler } from "./static.js";

function upstreamTransport(f: GatewayFlags) {
  const tls = f.upstream.startsWith("https:");
  return createGrpcTransport({
    baseUrl: f.upstream,
    nodeOptions: tls ? {
      ca: f.upstreamCa ? readFileSync(f.upstreamCa) : undefined,
      cert: f.upstreamCert ? readFileSync(f.upstreamCert) : undefined,
      key: f.upstreamKey ? readFileSync(f.upstreamKey) : undefined,
      servername: f.upstreamServerName || undefined,
    } : {},
    // Notice a hairsimd that went away while a stream is idle between frames.
    pingIntervalMs: 30_000,
  });
}

// Ready when hairsimd answers a ListSessions within 3 s; any answer but
// UNAVAILABLE or a timeout (UNAUTHENTICATED from a server with tenants)
// means it is there.
function readiness(upstream: Transport, name: string) {
  const client = createClient(HairSimulation, upstream);
  return async () => {
    try {
      await client.listSessions({ pageSize: 1 }, { timeoutMs: 3000 });
      return "";
    } catch (e) {
      const c = ConnectError.from(e);
      return c.code === Code.Unavailable || c.code === Code.DeadlineExceeded
        ? `${name}: ${Code[c.code]}: ${c.rawMessage}` : "";
    }
  };
}

function serve(f: GatewayFlags) {
  const upstream = upstreamTransport(f);
  const handler = connectNodeAdapter({
    routes: (router) => router.service(HairSimulation, forwardingService(upstream)),
    fallback: staticHandler(f.www, readiness(upstream, f.upstream)),
    readMaxBytes: f.maxMessageMib * 1024 * 1024,
    // Connect (the page) and gRPC-Web; native gRPC clients go to hairsimd.
    grpc: false,
  });
  const server = f.tlsCert
    ? http2.createSecureServer({ cert: readFileSync(f.tlsCert), key: readFileSync(f.tlsKey), allowHTTP1: true }, handler)
    : http.createServer(handler);
  const colon = f.listen.lastIndexOf(":");
  const host = f.listen.slice(0, colon).replace(/^\[|\]$/g, "");
  server.listen(Number(f.listen.slice(colon + 1)), host, () => {
    const port = (server.address() as AddressInfo).port;
    const scheme = f.tlsCert ? "https" : "http";
    const shown = host.includes(":") ? `[${host}]` : host;
    console.log(`hairsim-gateway: listening on ${scheme}://${shown}:${port}/ (port ${port}), forwarding to ${f.upstream}`);
  });
  server.on("error", (e) => {
    console.error(`hairsim-gateway: ${f.listen}: ${e.message}`);
    process.exit(1);
  });
  // SIGTERM (Kubernetes, scripts/salon): stop taking calls, end open
  // streams, and leave within 5 s.
  const stop = () => {
    server.close(() => process.exit(0));
    if ("closeAllConnections" in server) server.closeAllConnections();
    setTimeout(() => process.exit(0), 5000).unref();
  };
  process.on("SIGTERM", stop);
  process.on("SIGINT", stop);
}

const argv = process.argv.slice(2);
if (argv.includes("--help")) {
  console.log(usage());
  process.exit(0);
}
try {
  serve(parseFlags(argv, join(dirname(fileURLToPath(import.meta.url)), "www")));
} catch (e) {
  console.error(`hairsim-gateway: ${(e as Error).message}`);
  process.exit(2);
}
