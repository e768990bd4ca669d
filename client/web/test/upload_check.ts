// UploadGroom through the TLS gateway over Connect (a client stream needs
// HTTP/2, which the gateway serves over TLS): a hair file in 1 KiB chunks makes a session,
// and a stream that skips its request is refused by name. Prints the
// session's name; exits 1 on anything else.
//
//   node build/web/upload-check.js GATEWAY_URL CA_PEM TOKEN HAIR_FILE
import { readFileSync } from "node:fs";
import { ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport } from "@connectrpc/connect-node";
import { HairFileFormat, HairSimulation } from "../gen/hairsim/v1/hairsim_pb.js";

const [url, caFile, token, hairFile] = process.argv.slice(2);
if (!url || !caFile || !token || !hairFile)
  throw new Error("usage: upload-check GATEWAY_URL CA_PEM TOKEN HAIR_FILE");
const api = createClient(HairSimulation, createConnectTransport({
  baseUrl: url, httpVersion: "2", nodeOptions: { ca: readFileSync(caFile) },
}));
const headers = { authorization: `Bearer ${token}` };
const data = readFileSync(hairFile);

async function* messages() {
  yield { session: { groom: { strandsPerWisp: 4, file: { format: HairFileFormat.PLY } } } };
  for (let at = 0; at < data.length; at += 1024) yield { chunk: data.subarray(at, at + 1024) };
}
const { session } = await api.uploadGroom(messages(), { headers });
if (!session || session.groom?.preset !== "file") throw new Error(`no session from the file: ${session?.name}`);

async function* noRequest() {
  yield { chunk: data.subarray(0, 16) };
}
try {
  await api.uploadGroom(noRequest(), { headers });
  throw new Error("an upload without its request was accepted");
} catch (e) {
  const c = ConnectError.from(e);
  if (!c.rawMessage.includes("session")) throw new Error(`unclear refusal: ${c.rawMessage}`);
}
console.log(session.name);
