// Builds the salon: generates the protobuf code from proto/ into gen/,
// type-checks everything, and bundles the gateway (OUT/gateway.js, Node 20)
// and the page (OUT/www/), and the gateway's benchmark (OUT/gateway-bench.js). OUT: the first argument, default dist/ here.
// CMake's `web` target runs it into the build folder (build/web).
import { execFileSync } from "node:child_process";
import { cpSync, mkdirSync, rmSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import * as esbuild from "esbuild";

const here = dirname(fileURLToPath(import.meta.url));
const proto = join(here, "..", "..", "proto");
const bin = (name) => join(here, "node_modules", ".bin", name);

rmSync(join(here, "gen"), { recursive: true, force: true });
mkdirSync(join(here, "gen"));
execFileSync("protoc", [
  `--plugin=protoc-gen-es=${bin("protoc-gen-es")}`,
  `--es_out=${join(here, "gen")}`, "--es_opt=target=ts",
  `-I${proto}`, join(proto, "hairsim", "v1", "hairsim.proto"),
], { stdio: "inherit" });
execFileSync(bin("tsc"), ["-p", join(here, "tsconfig.json")], { stdio: "inherit" });

const out = process.argv[2] ?? join(here, "dist");
rmSync(out, { recursive: true, force: true });
const common = { bundle: true, sourcemap: true, logLevel: "warning", legalComments: "none" };
await esbuild.build({
  ...common, entryPoints: [join(here, "src", "gateway", "main.ts")],
  platform: "node", target: "node20", format: "esm", outfile: join(out, "gateway.js"),
});
await esbuild.build({
  ...common, entryPoints: [join(here, "bench", "gateway_bench.ts")],
  platform: "node", target: "node20", format: "esm", outfile: join(out, "gateway-bench.js"),
});
await esbuild.build({
  ...common, entryPoints: [join(here, "test", "upload_check.ts")],
  platform: "node", target: "node20", format: "esm", outfile: join(out, "upload-check.js"),
});
await esbuild.build({
  ...common, entryPoints: [join(here, "src", "page", "main.ts")],
  platform: "browser", target: "es2022", format: "esm", minify: true,
  outfile: join(out, "www", "app.js"),
});
cpSync(join(here, "www"), join(out, "www"), { recursive: true });
