// Every HairSimulation call a browser makes, forwarded to hairsimd over
// gRPC. The implementation is built from the service descriptor, so a
// method added to the proto is forwarded without a line here. Errors from
// hairsimd (a ConnectError with its code and message) reach the browser
// unchanged; a hairsimd that cannot be reached is UNAVAILABLE.
import type { DescMethod } from "@bufbuild/protobuf";
import { ConnectError, createClient, type Client, type HandlerContext, type ServiceImpl } from "@connectrpc/connect";
import type { Transport } from "@connectrpc/connect";
import { HairSimulation } from "../../gen/hairsim/v1/hairsim_pb.js";

// What passes from the browser to hairsimd: the session-routing header
// (the router sends a session's calls to its pod) and the caller's token.
export const forwardedHeaders = ["x-session-id", "authorization"] as const;

function callOptions(ctx: HandlerContext) {
  const headers = new Headers();
  for (const h of forwardedHeaders) {
    const v = ctx.requestHeader.get(h);
    if (v !== null) headers.set(h, v);
  }
  const timeoutMs = ctx.timeoutMs();
  return { headers, signal: ctx.signal, ...(timeoutMs !== undefined ? { timeoutMs } : {}) };
}

// hairsimd's error as the browser's: its code, message and details, but
// none of the upstream's gRPC response headers (content-type, grpc-status),
// which would otherwise go out as the Connect response's own.
function relayed(e: unknown): ConnectError {
  const c = ConnectError.from(e);
  const out = new ConnectError(c.rawMessage, c.code);
  out.details = c.details;
  return out;
}

type AnyClient = Record<string, (req: unknown, opts: unknown) => unknown>;

export function forwardingService(upstream: Transport): Partial<ServiceImpl<typeof HairSimulation>> {
  const client = createClient(HairSimulation, upstream) as Client<typeof HairSimulation>;
  const call = client as unknown as AnyClient;
  const impl: Record<string, unknown> = {};
  for (const method of HairSimulation.methods as DescMethod[]) {
    const name = method.localName;
    switch (method.methodKind) {
      case "unary":
        impl[name] = async (req: unknown, ctx: HandlerContext) => {
          try {
            return await call[name](req, callOptions(ctx));
          } catch (e) {
            throw relayed(e);
          }
        };
        break;
      case "server_streaming":
        impl[name] = async function* (req: unknown, ctx: HandlerContext) {
          try {
            yield* call[name](req, callOptions(ctx)) as AsyncIterable<unknown>;
          } catch (e) {
            throw relayed(e);
          }
        };
        break;
      case "client_streaming":
        // UploadGroom: the caller's messages stream on to hairsimd as they
        // come (over HTTP/2; a browser cannot send a client stream).
        impl[name] = async (reqs: AsyncIterable<unknown>, ctx: HandlerContext) => {
          try {
            return await call[name](reqs, callOptions(ctx));
          } catch (e) {
            throw relayed(e);
          }
        };
        break;
      default:
        throw new Error(`forward: ${method.methodKind} method ${name} is not forwarded`);
    }
  }
  return impl as Partial<ServiceImpl<typeof HairSimulation>>;
}
