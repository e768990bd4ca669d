// The page's one connection to the gateway (Connect protocol, binary), the
// metadata every call carries, and errors as a stylist can read them.
import { Code, ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport } from "@connectrpc/connect-web";
import { HairSimulation } from "../../gen/hairsim/v1/hairsim_pb.js";

export const api = createClient(
  HairSimulation,
  createConnectTransport({ baseUrl: location.origin, useBinaryFormat: true }),
);

// The tenant's token, where the server asks for one: from the address's
// "#token=..." (kept out of server logs and history), else saved earlier.
let token = new URLSearchParams(location.hash.slice(1)).get("token") ?? localStorage.getItem("hairsim-token") ?? "";
if (location.hash.includes("token=")) {
  localStorage.setItem("hairsim-token", token);
  history.replaceState(null, "", location.pathname + location.search);
}
export function setToken(t: string) {
  token = t.trim();
  localStorage.setItem("hairsim-token", token);
}

// Headers of a call, for the session `name` ("sessions/ID") if given: the
// router sends a session's calls to the pod whose name starts its id.
export function callHeaders(name?: string): Headers {
  const h = new Headers();
  if (token) h.set("authorization", `Bearer ${token}`);
  if (name) h.set("x-session-id", name.slice(name.indexOf("/") + 1));
  return h;
}

export function describe(e: unknown): string {
  if (e instanceof ConnectError) {
    const what: Partial<Record<Code, string>> = {
      [Code.Unauthenticated]: "The server needs an access token (Session panel)",
      [Code.PermissionDenied]: "This token may not use that session",
      [Code.Unavailable]: "The hair server cannot be reached",
      [Code.ResourceExhausted]: "The server is full",
      [Code.NotFound]: "The session is gone",
      [Code.InvalidArgument]: "The server refused a value",
    };
    return `${what[e.code] ?? Code[e.code]}: ${e.rawMessage}`;
  }
  return e instanceof Error ? e.message : String(e);
}

export function isCode(e: unknown, code: Code): boolean {
  return e instanceof ConnectError && e.code === code;
}
