// What the gateway costs a call: the same calls straight to hairsimd over
// gRPC and through the gateway over Connect (HTTP/1.1, binary, as the
// page makes them), alternated A/B, medians in ms as one JSON line.
//
//   node build/web/gateway-bench.js GATEWAY_URL HAIRSIMD_URL [ROUNDS]
import { createClient, type Client } from "@connectrpc/connect";
import { createConnectTransport, createGrpcTransport } from "@connectrpc/connect-node";
import { Encoding, HairSimulation } from "../gen/hairsim/v1/hairsim_pb.js";

const [gatewayUrl, hairsimdUrl, roundsArg] = process.argv.slice(2);
if (!gatewayUrl || !hairsimdUrl) throw new Error("usage: gateway-bench GATEWAY_URL HAIRSIMD_URL [ROUNDS]");
const rounds = Number(roundsArg ?? 40);
type Api = Client<typeof HairSimulation>;
const direct: Api = createClient(HairSimulation, createGrpcTransport({ baseUrl: hairsimdUrl }));
const gateway: Api = createClient(HairSimulation,
  createConnectTransport({ baseUrl: gatewayUrl, httpVersion: "1.1", useBinaryFormat: true }));

const median = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
async function timed(f: () => Promise<unknown>) {
  const t = performance.now();
  await f();
  return performance.now() - t;
}

const { session } = await direct.createSession({ groom: { preset: "figure5" }, seed: 1n });
const name = session!.name;
const headers = { "x-session-id": name.slice(name.indexOf("/") + 1) };
const calls: Record<string, (api: Api) => Promise<unknown>> = {
  get_session: (api) => api.getSession({ name }, { headers }),
  render_640x480_jpeg: (api) => api.renderFrame({ name, options: {
    camera: { kind: { case: "view", value: "three-quarter" } }, width: 640, height: 480, encoding: Encoding.JPEG } },
  { headers }),
};
const result: Record<string, unknown> = { rounds };
for (const [what, call] of Object.entries(calls)) {
  await call(direct);
  await call(gateway);
  const a: number[] = [], b: number[] = [];
  for (let i = 0; i < rounds; i++) {
    a.push(await timed(() => call(direct)));
    b.push(await timed(() => call(gateway)));
  }
  result[what] = { direct_ms: median(a), gateway_ms: median(b), ratio: median(b) / median(a) };
}
await direct.deleteSession({ name }, { headers });
console.log(JSON.stringify(result));
