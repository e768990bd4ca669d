#!/usr/bin/env python3
"""Offline checks of deploy/: the YAML parses, kustomize builds it (where
kubectl exists), probes and ports agree with hairsimd's flags, the router's
config is the rendered template, and the Dockerfile mirrors scripts/setup."""
import pathlib
import re
import shutil
import subprocess
import sys

import yaml

root = pathlib.Path(sys.argv[1])
k8s = root / "deploy" / "k8s"
errors = []


def check(cond, msg):
    if not cond:
        errors.append(msg)


docs = {}
for path in sorted(k8s.glob("*.yaml")):
    for doc in yaml.safe_load_all(path.read_text()):
        if doc:
            docs[(doc["kind"], doc.get("metadata", {}).get("name"))] = doc

kust = docs[("Kustomization", None)]
for res in kust["resources"]:
    check((k8s / res).exists(), f"kustomization lists missing {res}")

sts = docs[("StatefulSet", "hairsim")]
pod = sts["spec"]["template"]["spec"]
c = pod["containers"][0]
listen = next(a for a in c["args"] if a.startswith("--listen="))
port = int(listen.rsplit(":", 1)[1])
check(c["ports"][0]["containerPort"] == port, "containerPort differs from --listen")
for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
    check(c[probe]["grpc"]["port"] == port, f"{probe} is not a gRPC probe on {port}")
known = {"--listen", "--max-sessions", "--threads", "--render-contexts", "--idle-timeout",
         "--render-platform", "--pod"}
for a in c["args"]:
    check(a.split("=")[0] in known, f"hairsimd has no flag {a}")
env = {e["name"]: e for e in c["env"]}
check(env["HAIRSIM_POD"]["valueFrom"]["fieldRef"]["fieldPath"] == "metadata.name",
      "HAIRSIM_POD must be the pod name (session ids carry it)")
check(pod["terminationGracePeriodSeconds"] >= 15, "grace period shorter than the server's drain")
check("limits" in c["resources"] and "requests" in c["resources"], "resources need requests and limits")
check(pod["securityContext"]["runAsNonRoot"], "pods must run as non-root")

svc = docs[("Service", "hairsim")]
check(svc["spec"]["clusterIP"] == "None", "the pods' service must be headless")
check(svc["spec"]["ports"][0]["port"] == port, "headless service port differs")
check(sts["spec"]["serviceName"] == "hairsim", "StatefulSet must use the headless service")

# The router's config is exactly the rendered template, and routes to the pods' port.
rendered = subprocess.run([str(root / "deploy/nginx/render.sh"), "k8s", "/var/run/hairsim", "hairsim",
                           str(sts["spec"]["replicas"])], capture_output=True, text=True, check=True).stdout
check(rendered == (k8s / "nginx.conf").read_text(),
      "deploy/k8s/nginx.conf is stale: run deploy/nginx/render.sh k8s /var/run/hairsim hairsim 3")
check(f":{port};" in rendered, "the router does not route to the pods' port")
router = docs[("Deployment", "hairsim-router")]
listen_router = re.search(r"listen [0-9.]+:(\d+) http2", rendered)
check(listen_router is not None, "router config does not listen with http2")
check(router["spec"]["template"]["spec"]["containers"][0]["ports"][0]["containerPort"] ==
      int(listen_router.group(1)), "router containerPort differs from nginx listen")
for needle in ("client_max_body_size", "grpc_read_timeout", "x_session_id"):
    check(needle in rendered, f"router config lacks {needle}")

# The Dockerfile's build stage installs every package scripts/setup installs for the build.
setup = (root / "scripts/setup").read_text()
pkgs = re.search(r"packages=\((.*?)\)", setup, re.S).group(1).split()
docker = (root / "deploy/Dockerfile").read_text()
for p in pkgs:
    if p in ("nginx", "python3", "python3-yaml", "git"):
        continue  # test-only tools
    check(p in docker, f"Dockerfile does not install {p} (scripts/setup does)")
check("USER 10001" in docker, "the runtime image must run as a non-root user")
check('ENTRYPOINT ["/usr/local/bin/hairsimd"' in docker, "hairsimd must be the entrypoint")

kubectl = shutil.which("kubectl")
if kubectl:
    r = subprocess.run([kubectl, "kustomize", str(k8s)], capture_output=True, text=True)
    check(r.returncode == 0, "kubectl kustomize failed: " + r.stderr.strip())
    check("kind: StatefulSet" in r.stdout and "kind: ConfigMap" in r.stdout, "kustomize output incomplete")

if errors:
    print("\n".join("manifests: " + e for e in errors))
    sys.exit(1)
print("manifests: ok" + (" (kustomize built)" if kubectl else " (no kubectl here)"))
