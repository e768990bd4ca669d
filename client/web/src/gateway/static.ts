// The page's files, read once at start (a few hundred KB), and the
// gateway's probes: /healthz (the process serves) and /readyz (hairsimd
// answers: `ready` resolves to "" or why not). Only these paths exist:
// nothing under the folder is reachable by a crafted path.
import { readFileSync } from "node:fs";
import { join } from "node:path";
import type { ConnectNodeAdapterOptions } from "@connectrpc/connect-node";

const files: Record<string, string> = {
  "/index.html": "text/html; charset=utf-8",
  "/app.js": "text/javascript; charset=utf-8",
  "/app.js.map": "application/json",
  "/style.css": "text/css; charset=utf-8",
};

export function staticHandler(dir: string, ready: () => Promise<string>):
  NonNullable<ConnectNodeAdapterOptions["fallback"]> {
  const loaded = new Map<string, Buffer>();
  for (const name of Object.keys(files)) loaded.set(name, readFileSync(join(dir, name.slice(1))));
  return (req, res) => {
    const path = new URL(req.url ?? "/", "http://x").pathname;
    if (path === "/healthz") {
      res.writeHead(200, { "content-type": "text/plain" });
      res.end("ok\n");
      return;
    }
    if (path === "/readyz") {
      void ready().then((why) => {
        res.writeHead(why ? 503 : 200, { "content-type": "text/plain" });
        res.end(why ? `not ready: ${why}\n` : "ready\n");
      });
      return;
    }
    const name = path === "/" ? "/index.html" : path;
    const body = loaded.get(name);
    if (body === undefined || (req.method !== "GET" && req.method !== "HEAD")) {
      res.writeHead(404, { "content-type": "text/plain" });
      res.end(`no such page: ${path}\n`);
      return;
    }
    res.writeHead(200, {
      "content-type": files[name],
      "cache-control": "no-cache",
      // The page talks only to this origin and shows images it made itself.
      "content-security-policy":
        "default-src 'self'; img-src 'self' blob:; style-src 'self'; connect-src 'self'; frame-ancestors 'none'",
      "x-content-type-options": "nosniff",
    });
    if (req.method === "HEAD") res.end();
    else res.end(body);
  };
}
