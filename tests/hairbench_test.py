#!/usr/bin/env python3
"""hairbench prints the JSON object docs/PERFORMANCE.md reads, with sane values, and
rejects bad arguments with a message. Usage: hairbench_test.py HAIRBENCH"""
import json
import subprocess
import sys

bench = sys.argv[1]


def run(*args):
    return subprocess.run([bench, *args], capture_output=True, text=True, timeout=240)


def check(cond, what):
    if not cond:
        print("FAIL:", what)
        sys.exit(1)


r = run("--scenario", "figure5", "--frames", "3", "--threads", "2", "--json")
check(r.returncode == 0, "figure5 run exits 0: " + r.stderr)
d = json.loads(r.stdout)
check(d["scenario"] == "figure5", "scenario named")
check(d["interaction"] == "pairwise", "the pairwise model by default")
check((d["wisps"], d["strands"], d["nodes"]) == (484, 9680, 484 * 16), "figure-5 sizes")
check((d["threads"], d["frames"]) == (2, 3), "threads and frames echoed")
for key in ("sim_ms_per_frame", "render_ms_per_frame", "rpc_frame_ms"):
    check(0 < d[key]["median"] <= d[key]["p90"], key + " median and p90")
stages = ("substances", "forces", "solve", "local_skeleton", "hair_collision",
          "body_collision", "bonds")
check(set(d["stages"]) == set(stages), "every named stage")
check(d["stages"]["hair_collision"] > 0 and d["stages"]["forces"] > 0, "stages timed")
check(d["encode_png_ms"] > 0 and d["encode_jpeg_ms"] > 0, "encodings timed")
passes = d["render_passes_ms"]
check(set(passes) == {"upload", "shadow", "body", "hair", "composite", "readback"},
      "every render pass")
check(passes["hair"] > 0 and passes["body"] > 0, "render passes timed")
check(sum(passes.values()) <= d["render_ms_per_frame"]["p90"] * 1.5, "passes within the frame")
parts = d["rpc_parts_ms"]
check(all(parts[k] > 0 for k in ("step", "geometry", "render", "encode")), "rpc parts")
check(d["strand_stride"] >= 1 and d["rpc_strand_stride"] >= 1, "level of detail reported")
check(0 < d["host_parallelism"] <= 64, "host parallelism")

r = run("--scenario", "figure5-wet", "--frames", "2", "--no-render", "--json")
d = json.loads(r.stdout)
check(r.returncode == 0 and d["render_ms_per_frame"]["median"] == 0, "--no-render")
check(d["rpc_frame_ms"]["median"] == 0, "no render, no round trip")

r = run("--scenario", "no-such-scene", "--json")
check(r.returncode != 0 and "unknown scenario no-such-scene" in r.stderr, "unknown scenario")
r = run("--frames", "0")
check(r.returncode != 0 and "--frames" in r.stderr, "frames must be positive")
r = run("--scenario", "figure5", "--frames", "2", "--interaction", "volumetric", "--json")
check(r.returncode == 0, "volumetric run exits 0: " + r.stderr)
d = json.loads(r.stdout)
check(d["interaction"] == "volumetric" and d["stages"]["hair_collision"] > 0, "the volumetric model runs")
check(d["rpc_frame_ms"]["median"] > 0, "through the service too")
r = run("--interaction", "hybrid")
check(r.returncode != 0 and "--interaction: 'hybrid'" in r.stderr, "unknown interaction")

r = run("--bogus")
check(r.returncode != 0 and "unknown argument --bogus" in r.stderr, "unknown argument")
print("ok")
