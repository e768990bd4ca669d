#!/usr/bin/env python3
"""deploy/ checked by running what it runs.

  manifests_test.py ROOT HAIRSIMD HAIRCTL [GATEWAY_JS]

- hairsimd starts with the container's command line as Kubernetes builds it
  (the Dockerfile's ENTRYPOINT, then the StatefulSet's args verbatim, the
  pod's environment) and each probe's own command answers SERVING; the
  image's own default (ENTRYPOINT + CMD) serves too. Each runs in network
  and mount namespaces of its own, so the manifest's 0.0.0.0:PORT binds
  nothing on the host and its Secrets (certificates made here with
  make_certs.sh) are where the manifest mounts them.
- nginx -t accepts the router's rendered config with the Deployment's
  command line, in a mount namespace where its emptyDir, its Secrets and
  the cluster's DNS name exist.
- The salon's gateway (given GATEWAY_JS, the build's bundle) starts with
  its image's ENTRYPOINT and the Deployment's args, and its probes' paths
  answer on its port over TLS, with its Secrets where it mounts them.
- The YAML parses and agrees with itself (ports, probes, services, the
  security settings), and the Dockerfile mirrors scripts/setup.
"""
import hashlib
import json
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

import yaml

root = pathlib.Path(sys.argv[1]).resolve()
hairsimd, hairctl = sys.argv[2], sys.argv[3]
gateway_js = sys.argv[4] if len(sys.argv) > 4 else None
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
port = c["ports"][0]["containerPort"]
probes = [c[p]["exec"]["command"] for p in ("startupProbe", "readinessProbe", "livenessProbe")]
for cmd in probes:
    check(cmd[0] == "/usr/local/bin/hairctl" and "health" in cmd[-2:], f"probe {cmd} is not hairctl health")
    check(f"127.0.0.1:{port}" in cmd, f"probe {cmd} does not ask port {port}")
# Ready only when serving; started and alive while health answers at all
# (a pod restoring its sessions answers NOT_SERVING).
check("--answering" not in probes[1], "the readiness probe must need SERVING")
check(all("--answering" in probes[k] for k in (0, 2)),
      "the startup and liveness probes must pass while the pod restores (health --answering)")
env = {e["name"]: e for e in c["env"]}
check(env["HAIRSIM_POD"]["valueFrom"]["fieldRef"]["fieldPath"] == "metadata.name",
      "HAIRSIM_POD must be the pod name (session ids carry it)")
check(pod["terminationGracePeriodSeconds"] >= 15, "grace period shorter than the server's drain")
check("limits" in c["resources"] and "requests" in c["resources"], "resources need requests and limits")
check(pod["securityContext"]["runAsNonRoot"], "pods must run as non-root")

# Both workloads: least privilege, a pinned image, probes with timeouts.
router = docs[("Deployment", "hairsim-router")]
gateway = docs[("Deployment", "hairsim-gateway")]
gpod = gateway["spec"]["template"]["spec"]
for name, spec in (("hairsim", pod), ("hairsim-router", router["spec"]["template"]["spec"]),
                   ("hairsim-gateway", gpod)):
    psc = spec.get("securityContext", {})
    check(psc.get("runAsNonRoot") is True, f"{name}: runAsNonRoot")
    check(psc.get("seccompProfile", {}).get("type") == "RuntimeDefault", f"{name}: seccomp RuntimeDefault")
    for ctr in spec["containers"]:
        sc = ctr.get("securityContext", {})
        check(sc.get("allowPrivilegeEscalation") is False, f"{name}: allowPrivilegeEscalation")
        check(sc.get("readOnlyRootFilesystem") is True, f"{name}: readOnlyRootFilesystem")
        check(sc.get("capabilities", {}).get("drop") == ["ALL"], f"{name}: drop all capabilities")
        check(":" in ctr["image"] and not ctr["image"].endswith(":latest"), f"{name}: image tag pinned")
        for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
            if probe in ctr:
                check(ctr[probe].get("timeoutSeconds", 1) >= 3, f"{name}: {probe} timeout under 3 s")
    for vol in spec.get("volumes", []):
        if "emptyDir" in vol:
            check("sizeLimit" in vol["emptyDir"], f"{name}: emptyDir {vol['name']} has no size limit")
# Only the router reaches the pods' port.
np = docs.get(("NetworkPolicy", "hairsim-pods"))
check(np is not None, "no NetworkPolicy for the pods")
if np:
    check(np["spec"]["podSelector"]["matchLabels"] == {"app": "hairsim"}, "pods' policy selects other pods")
    ingress = np["spec"]["ingress"]
    to_api = [r for r in ingress if {"protocol": "TCP", "port": port} in r["ports"]]
    check(len(to_api) == 1 and to_api[0]["from"] == [{"podSelector": {"matchLabels": {"app": "hairsim-router"}}}]
          and to_api[0]["ports"] == [{"protocol": "TCP", "port": port}],
          "the pods' port must be open to the router only")
    metrics_args = [a for a in c["args"] if a.startswith("--metrics-listen=")]
    check(len(metrics_args) == 1, "the pods serve no metrics")
    if metrics_args:
        mport = int(metrics_args[0].rsplit(":", 1)[1])
        annotations = sts["spec"]["template"]["metadata"].get("annotations", {})
        check(annotations.get("prometheus.io/port") == str(mport), "scrape annotations name another port")
        to_metrics = [r for r in ingress if {"protocol": "TCP", "port": mport} in r["ports"]]
        check(len(to_metrics) == 1, "the NetworkPolicy does not let Prometheus scrape")
        # Plaintext with tenants' names: Prometheus pods of a monitoring
        # namespace only, never every namespace.
        for rule in to_metrics:
            for peer in rule.get("from", [{}]):
                check(peer.get("namespaceSelector", {}).get("matchLabels")
                      and peer.get("podSelector", {}).get("matchLabels"),
                      f"the metrics port is open to {peer or 'everyone'}, not a monitoring namespace's Prometheus")
ignore = (root / ".dockerignore").read_text().split() if (root / ".dockerignore").exists() else []
check(".git" in ignore and "build" in ignore, ".dockerignore must leave out .git and build trees")

svc = docs[("Service", "hairsim")]
check(svc["spec"].get("publishNotReadyAddresses") is True,
      "the headless service must publish not-ready pods (a readiness blip keeps sessions reachable)")
check(svc["spec"]["clusterIP"] == "None", "the pods' service must be headless")
check(svc["spec"]["ports"][0]["port"] == port, "headless service port differs")
check(sts["spec"]["serviceName"] == "hairsim", "StatefulSet must use the headless service")

# The Dockerfile: the build stage installs what scripts/setup installs for
# the build; the runtime runs hairsimd as a non-root user.
setup = (root / "scripts/setup").read_text()
pkgs = re.search(r"packages=\((.*?)\)", setup, re.S).group(1).split()
docker = (root / "deploy/Dockerfile").read_text()
for p in pkgs:
    if p in ("nginx", "python3", "python3-yaml", "git", "openssl", "iproute2", "prometheus",
             "clang-14", "libfuzzer-14-dev", "chromium", "curl", "ffmpeg"):
        continue  # test-only tools (the fuzz build, the browser test); ffmpeg: hairctl --mp4's, a client's
    check(p in docker, f"Dockerfile does not install {p} (scripts/setup does)")
check("USER 10001" in docker, "the runtime image must run as a non-root user")


def exec_form(instruction, dockerfile=docker):
    """The JSON array of the Dockerfile's last INSTRUCTION, or []."""
    found = re.findall(rf"^{instruction}\s+(\[.*\])\s*$", dockerfile, re.M)
    return json.loads(found[-1]) if found else []


entrypoint, cmd = exec_form("ENTRYPOINT"), exec_form("CMD")
check(entrypoint[:1] == ["/usr/local/bin/hairsimd"], "hairsimd must be the entrypoint")


def image_path(argv):
    """argv with the image's binaries replaced by the build's."""
    image = {"/usr/local/bin/hairsimd": hairsimd, "/usr/local/bin/hairctl": hairctl}
    return [image.get(a, a) for a in argv]


# Certificates for the pods' names and for the router, made here, placed
# where the manifests mount their Secrets.
certs = pathlib.Path(tempfile.mkdtemp())
subprocess.run([str(root / "tests/make_certs.sh"), str(certs), "hairsim.hairsim.svc.cluster.local",
                "*.hairsim.hairsim.svc.cluster.local", "localhost"], check=True)
secrets = {"/var/run/secrets/hairsim/tls": {"tls.crt": "server.crt", "tls.key": "server.key",
                                            "ca.crt": "ca.crt"},
           "/var/run/secrets/hairsim/router": {"tls.crt": "server.crt", "tls.key": "server.key"},
           "/var/run/secrets/hairsim/pods-ca": {"ca.crt": "ca.crt"},
           "/var/run/secrets/hairsim/tokens": {"tokens": "tokens"},
           "/var/run/secrets/hairsim/gateway": {"tls.crt": "server.crt", "tls.key": "server.key"},
           "/var/run/secrets/hairsim/router-ca": {"ca.crt": "ca.crt"}}
# A tenants file as the hairsim-tokens Secret holds one.
(certs / "tokens").write_text(hashlib.sha256(b"probe-test").hexdigest() + " salon-a 4\n")


def with_secrets():
    """Shell lines that, in a new mount namespace, put a tmpfs on /run
    (/var/run) and the Secrets' files where the manifests mount them."""
    lines = ["mount --make-rprivate /", "mount -t tmpfs tmpfs /run",
             # The pods' state volume (a volumeClaimTemplate) at its mount path.
             "mount -t tmpfs tmpfs /var/lib", "mkdir -p /var/lib/hairsim"]
    for path, files in secrets.items():
        lines.append(f"mkdir -p {shlex.quote(path)}")
        for name, src in files.items():
            lines.append(f"cp {shlex.quote(str(certs / src))} {shlex.quote(path + '/' + name)}")
    return "\n".join(lines)


def serves_health(argv, probe, environment):
    """Runs argv (the image's hairsimd replaced by the build's) in network
    and mount namespaces of its own, its Secrets in place, until `probe` (a
    command) answers SERVING, or 60 s; returns (ok, output)."""
    script = f"""
set -u
{with_secrets()}
ip link set lo up
env {' '.join(shlex.quote(f'{k}={v}') for k, v in environment.items())} {shlex.join(image_path(argv))} &
pid=$!
for i in $(seq 1 120); do
  if {shlex.join(image_path(probe))} 2>/dev/null | grep -qx SERVING; then
    kill -TERM $pid; wait $pid; exit 0
  fi
  kill -0 $pid 2>/dev/null || {{ wait $pid; echo "hairsimd exited with $?"; exit 1; }}
  sleep 0.5
done
kill -KILL $pid; echo "hairsimd did not serve health in 60 s"; exit 1
"""
    r = subprocess.run(["unshare", "--net", "--mount", "bash", "-c", script], capture_output=True,
                       text=True, timeout=120)
    return r.returncode == 0, (r.stdout + r.stderr).strip()


pod_env = {"HAIRSIM_POD": "hairsim-0"}
# Kubernetes: args replace the image's CMD and follow its ENTRYPOINT.
for probe in probes:
    ok, out = serves_health(entrypoint + c["args"], probe, pod_env)
    check(ok, f"the StatefulSet's command line {entrypoint + c['args']} does not answer {probe}: {out}")
ok, out = serves_health(entrypoint + cmd, probes[0], pod_env)
check(ok, f"the image's default command line {entrypoint + cmd} does not serve: {out}")
mounted = {m["mountPath"]: m["name"] for m in c["volumeMounts"]}
state_dir = next(a.split("=", 1)[1] for a in c["args"] if a.startswith("--state-dir="))
claims = {t["metadata"]["name"] for t in sts["spec"].get("volumeClaimTemplates", [])}
check(any(state_dir.startswith(path + "/") and name in claims for path, name in mounted.items()),
      f"--state-dir {state_dir} is not on a volume of the pod's own (volumeClaimTemplates)")
check(pod["securityContext"].get("fsGroup") == pod["securityContext"]["runAsUser"],
      "the state volume must be writable by the pod's user (fsGroup)")
volumes = {v["name"]: v for v in pod["volumes"]}
check(volumes[mounted["/var/run/secrets/hairsim/tls"]]["secret"]["secretName"] == "hairsim-tls",
      "the pods' certificate is not the hairsim-tls Secret")
# And a flag hairsimd does not know is refused, not ignored (the check above
# cannot pass by accident).
r = subprocess.run([hairsimd, "--listen=127.0.0.1:1", "--no-such-flag=1"], capture_output=True,
                   text=True, timeout=30)
check(r.returncode == 2, f"hairsimd accepted an unknown flag (exit {r.returncode})")

# The router's config is exactly the rendered template, and routes to the pods' port.
rendered = subprocess.run([str(root / "deploy/nginx/render.sh"), "k8s", "/var/run/hairsim", "hairsim",
                           str(sts["spec"]["replicas"])], capture_output=True, text=True, check=True).stdout
check(rendered == (k8s / "nginx.conf").read_text(),
      "deploy/k8s/nginx.conf is stale: run deploy/nginx/render.sh k8s /var/run/hairsim hairsim 3")
check(f":{port};" in rendered, "the router does not route to the pods' port")
rpod = router["spec"]["template"]["spec"]
rc = rpod["containers"][0]
listen_router = re.search(r"listen [0-9.]+:(\d+) ssl http2", rendered)
check(listen_router is not None, "router config does not listen with TLS and http2")
check(rc["ports"][0]["containerPort"] == int(listen_router.group(1)),
      "router containerPort differs from nginx listen")
for needle in ("client_max_body_size", "grpc_read_timeout", "x_session_id"):
    check(needle in rendered, f"router config lacks {needle}")

# nginx -t with the Deployment's command: the -c file is the ConfigMap's key
# at its mount path; the emptyDir and the Secrets at their mount paths; the
# cluster's DNS name for the resolver in /etc/hosts (a mount namespace: the
# host is untouched).
mounts = {m["name"]: m["mountPath"] for m in rc["volumeMounts"]}
command = list(rc["command"])
conf_path = command[command.index("-c") + 1]
check(conf_path == mounts["config"] + "/nginx.conf", "nginx -c is not the ConfigMap's nginx.conf")
command[command.index("-c") + 1] = str(k8s / "nginx.conf")
resolver = re.search(r"resolver (\S+)", rendered).group(1)
nginx = shutil.which(command[0]) or "/usr/sbin/nginx"
with tempfile.TemporaryDirectory() as tmp:
    hosts = pathlib.Path(tmp) / "hosts"
    hosts.write_text(f"127.0.0.1 localhost\n127.0.0.1 {resolver}\n")
    for name in ("tls", "pods-ca"):
        check(mounts[name] in secrets, f"the router mounts {name} at {mounts[name]}, not a known Secret path")
    script = f"""
set -eu
{with_secrets()}
mkdir -p {shlex.quote(mounts['run'])}
mount --bind {shlex.quote(str(hosts))} /etc/hosts
exec {shlex.quote(nginx)} {shlex.join(command[1:])} -t
"""
    r = subprocess.run(["unshare", "--mount", "bash", "-c", script], capture_output=True, text=True,
                       timeout=60)
    check(r.returncode == 0 and "test is successful" in r.stderr,
          f"nginx -t refuses the router's config: {(r.stdout + r.stderr).strip()}")

# The gateway: its image's command line with the Deployment's args, its
# probes' paths on its port; it talks to the router's Service port.
gc = gpod["containers"][0]
gport = gc["ports"][0]["containerPort"]
gargs = dict(a[2:].split("=", 1) for a in gc["args"])
check(gargs["listen"] == f"0.0.0.0:{gport}", "the gateway listens on another port than its containerPort")
rsvc = docs[("Service", "hairsim-router")]
check(gargs["upstream"] == f"https://hairsim-router.hairsim.svc.cluster.local:{rsvc['spec']['ports'][0]['port']}",
      f"the gateway's --upstream {gargs['upstream']} is not the router's Service")
gnp = docs[("NetworkPolicy", "hairsim-gateway")]["spec"]
check(gnp["ingress"][0]["ports"] == [{"protocol": "TCP", "port": gport}], "the gateway's port is not open")
check({"protocol": "TCP", "port": rc["ports"][0]["containerPort"]} in gnp["egress"][0]["ports"],
      "the gateway may not reach the router's pods")
gmounts = {m["mountPath"]: m["name"] for m in gc["volumeMounts"]}
gvolumes = {v["name"]: v["secret"]["secretName"] for v in gpod["volumes"]}
for path, secret in (("/var/run/secrets/hairsim/gateway", "hairsim-gateway-tls"),
                     ("/var/run/secrets/hairsim/router-ca", "hairsim-router-ca")):
    check(gvolumes.get(gmounts.get(path)) == secret, f"the gateway does not mount {secret} at {path}")
gdocker = (root / "deploy/gateway.Dockerfile").read_text()
gentry, gcmd = exec_form("ENTRYPOINT", gdocker), exec_form("CMD", gdocker)
check(gentry[:1] == ["node"] and gentry[-1] == "/app/gateway.js", "the gateway image must run node /app/gateway.js")
check("USER 10002" in gdocker and gpod["securityContext"]["runAsUser"] == 10002,
      "the gateway runs as its image's non-root user")


def gateway_answers(argv, paths):
    """Runs argv (the image's /app/gateway.js replaced by the build's) in
    network and mount namespaces of its own with its Secrets in place, and
    GETs each path over HTTPS on the gateway's port; returns (ok, output)."""
    argv = [gateway_js if a == "/app/gateway.js" else a for a in argv]
    gets = "\n".join(f"curl -sk --max-time 10 -w ' [{p} %{{http_code}}]' https://127.0.0.1:{gport}{p}"
                     for p in paths)
    script = f"""
set -u
{with_secrets()}
ip link set lo up
{shlex.join(argv)} &
pid=$!
for i in $(seq 1 100); do
  curl -sk --max-time 2 -o /dev/null https://127.0.0.1:{gport}/healthz && break
  kill -0 $pid 2>/dev/null || {{ wait $pid; echo "the gateway exited with $?"; exit 1; }}
  sleep 0.2
done
{gets}
kill -TERM $pid; wait $pid
"""
    r = subprocess.run(["unshare", "--net", "--mount", "bash", "-c", script], capture_output=True,
                       text=True, timeout=120)
    return r.returncode == 0, (r.stdout + r.stderr).strip()


if gateway_js:
    live, ready = gc["livenessProbe"]["httpGet"], gc["readinessProbe"]["httpGet"]
    for probe in (live, ready):
        check(probe["scheme"] == "HTTPS" and probe["port"] == gc["ports"][0]["name"],
              f"probe {probe} is not HTTPS on the gateway's port")
    ok, out = gateway_answers(gentry + gc["args"], [live["path"], ready["path"], "/"])
    check(ok and f"[{live['path']} 200]" in out, f"the Deployment's gateway does not answer {live['path']}: {out}")
    # No router in this namespace: not ready, and it says which upstream.
    check("not ready: https://hairsim-router.hairsim.svc.cluster.local" in out and f"[{ready['path']} 503]" in out,
          f"{ready['path']} without a router: {out}")
    check("<title>hairsim salon</title>" in out and "[/ 200]" in out,
          f"the Deployment's gateway serves no page: {out[-300:]}")
    ok, out = gateway_answers(gentry + gcmd, ["/healthz"])
    check(ok and "[/healthz 200]" in out, f"the gateway image's default command line does not serve: {out}")
    r = subprocess.run(["node", gateway_js, "--listen=127.0.0.1:0", "--no-such-flag=1"],
                       capture_output=True, text=True, timeout=30)
    check(r.returncode == 2 and "--no-such-flag" in r.stderr, f"the gateway took an unknown flag: {r.stderr}")

kubectl = shutil.which("kubectl")
if kubectl:
    r = subprocess.run([kubectl, "kustomize", str(k8s)], capture_output=True, text=True)
    check(r.returncode == 0, "kubectl kustomize failed: " + r.stderr.strip())
    check("kind: StatefulSet" in r.stdout and "kind: ConfigMap" in r.stdout, "kustomize output incomplete")

shutil.rmtree(certs)
if errors:
    print("\n".join("manifests: " + e for e in errors))
    sys.exit(1)
print("manifests: ok" + (" (kustomize built)" if kubectl else " (no kubectl here)"))
