// The gateway's command line: one table, so --help, parsing and the error
// for a bad flag come from the same place. Accepts "--flag value" and
// "--flag=value".
import { existsSync } from "node:fs";

export interface GatewayFlags {
  listen: string;              // HOST:PORT served to browsers (port 0: any free)
  upstream: string;            // hairsimd (or the router): http://HOST:PORT or https://...
  upstreamCa: string;          // PEM bundle that signs hairsimd's certificate
  upstreamCert: string;        // client certificate, where hairsimd asks for one
  upstreamKey: string;
  upstreamServerName: string;  // name to check hairsimd's certificate against
  tlsCert: string;             // serve HTTPS (HTTP/1.1 and HTTP/2) with this pair
  tlsKey: string;
  www: string;                 // the page's files
  maxMessageMib: number;       // largest request message accepted from a browser
}

interface Flag {
  name: string;
  value: string;
  help: string;
  set: (f: GatewayFlags, v: string) => void;
}

const file = (name: string) => (v: string) => {
  if (!existsSync(v)) throw new Error(`${name}: no such file '${v}'`);
  return v;
};

const table: Flag[] = [
  { name: "--listen", value: "HOST:PORT", help: "address to serve the page and the API on (default 127.0.0.1:8080)",
    set: (f, v) => { f.listen = v; } },
  { name: "--upstream", value: "URL", help: "hairsimd or its router (default http://127.0.0.1:50051)",
    set: (f, v) => {
      if (!/^https?:\/\/[^/]+$/.test(v)) throw new Error(`--upstream: '${v}' is not http(s)://HOST:PORT`);
      f.upstream = v;
    } },
  { name: "--upstream-ca", value: "FILE", help: "CA bundle for hairsimd's certificate (https upstream)",
    set: (f, v) => { f.upstreamCa = file("--upstream-ca")(v); } },
  { name: "--upstream-cert", value: "FILE", help: "client certificate for hairsimd",
    set: (f, v) => { f.upstreamCert = file("--upstream-cert")(v); } },
  { name: "--upstream-key", value: "FILE", help: "client key for hairsimd",
    set: (f, v) => { f.upstreamKey = file("--upstream-key")(v); } },
  { name: "--upstream-server-name", value: "NAME", help: "name hairsimd's certificate must carry",
    set: (f, v) => { f.upstreamServerName = v; } },
  { name: "--tls-cert", value: "FILE", help: "serve HTTPS with this certificate chain",
    set: (f, v) => { f.tlsCert = file("--tls-cert")(v); } },
  { name: "--tls-key", value: "FILE", help: "the key of --tls-cert",
    set: (f, v) => { f.tlsKey = file("--tls-key")(v); } },
  { name: "--www", value: "DIR", help: "the page's files (default: www beside gateway.js)",
    set: (f, v) => { f.www = v; } },
  { name: "--max-message-mib", value: "MIB", help: "largest request message, MiB (default 16; [1, 128])",
    set: (f, v) => {
      const n = Number(v);
      if (!Number.isInteger(n) || n < 1 || n > 128) throw new Error(`--max-message-mib: '${v}' is not an integer in [1, 128]`);
      f.maxMessageMib = n;
    } },
];

export function usage(): string {
  const rows = table.map((f) => `  ${`${f.name} ${f.value}`.padEnd(30)} ${f.help}`);
  return ["usage: hairsim-gateway [flags]", ...rows, "  --help                         this text"].join("\n");
}

// Throws an Error naming the flag on any bad argument.
export function parseFlags(argv: string[], defaultWww: string): GatewayFlags {
  const f: GatewayFlags = {
    listen: "127.0.0.1:8080", upstream: "http://127.0.0.1:50051", upstreamCa: "", upstreamCert: "",
    upstreamKey: "", upstreamServerName: "", tlsCert: "", tlsKey: "", www: defaultWww, maxMessageMib: 16,
  };
  for (let i = 0; i < argv.length; ++i) {
    const arg = argv[i];
    const eq = arg.indexOf("=");
    const name = eq < 0 ? arg : arg.slice(0, eq);
    const flag = table.find((t) => t.name === name);
    if (!flag) throw new Error(`unknown flag '${name}' (see --help)`);
    let value = eq < 0 ? argv[++i] : arg.slice(eq + 1);
    if (value === undefined) throw new Error(`${name}: needs a value (${flag.value})`);
    flag.set(f, value);
  }
  if (!/^[^:]+:\d+$/.test(f.listen) && !/^\[.*\]:\d+$/.test(f.listen))
    throw new Error(`--listen: '${f.listen}' is not HOST:PORT`);
  if (!f.tlsCert !== !f.tlsKey) throw new Error("--tls-cert and --tls-key go together");
  if (!f.upstreamCert !== !f.upstreamKey) throw new Error("--upstream-cert and --upstream-key go together");
  const tlsUpstream = f.upstream.startsWith("https:");
  if (!tlsUpstream && (f.upstreamCa || f.upstreamCert || f.upstreamServerName))
    throw new Error("--upstream-ca, --upstream-cert and --upstream-server-name need an https --upstream");
  return f;
}
