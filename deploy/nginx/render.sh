#!/usr/bin/env bash
# Renders hairsim.conf.template.
#   render.sh k8s PREFIX NAMESPACE REPLICAS                 -> the router's config in the cluster
#   render.sh loopback PREFIX LISTEN TLSDIR POD=ADDR [...]  -> the same config for loopback tests
# In the cluster the router's certificate and the pods' CA come from
# Secrets mounted under /var/run/secrets/hairsim; for loopback from TLSDIR
# (tests/make_certs.sh: server.crt/key for the router, ca.crt for the pods,
# both for the name localhost).
set -euo pipefail
template="$(dirname "$0")/hairsim.conf.template"
mode=$1
prefix=$2
shift 2
if [ "$mode" = k8s ]; then
  ns=$1
  replicas=$2
  resolver="resolver kube-dns.kube-system.svc.cluster.local valid=10s ipv6=off;"
  listen="0.0.0.0:8080"
  podmap="\"~^(?<n>hairsim-[0-9]+)\$\" \$n.hairsim.$ns.svc.cluster.local:50051;"
  # Session-less calls: the headless service, resolved per request (any ready pod).
  any="hairsim.$ns.svc.cluster.local:50051"
  upstreams=""
  tls_cert=/var/run/secrets/hairsim/router/tls.crt
  tls_key=/var/run/secrets/hairsim/router/tls.key
  tls_ca=/var/run/secrets/hairsim/pods-ca/ca.crt
  tls_name="hairsim.$ns.svc.cluster.local"
  : "$replicas"  # pods are found through DNS; the count only documents the call
elif [ "$mode" = loopback ]; then
  listen=$1
  tls=$2
  shift 2
  tls_cert=$tls/server.crt
  tls_key=$tls/server.key
  tls_ca=$tls/ca.crt
  tls_name=localhost
  resolver=""
  podmap=""
  servers=""
  for pair in "$@"; do
    podmap="$podmap ${pair%%=*} ${pair#*=};"
    servers="$servers server ${pair#*=};"
  done
  any="hairsim_any"
  upstreams="upstream hairsim_any { $servers }"
else
  echo "render.sh: k8s or loopback" >&2
  exit 2
fi
sed -e "s|@PREFIX@|$prefix|g" -e "s|@LISTEN@|$listen|g" -e "s|@RESOLVER@|$resolver|g" \
    -e "s|@POD_MAP@|$podmap|g" -e "s|@ANY_POD@|$any|g" -e "s|@UPSTREAMS@|$upstreams|g" \
    -e "s|@TLS_CERT@|$tls_cert|g" -e "s|@TLS_KEY@|$tls_key|g" -e "s|@TLS_CA@|$tls_ca|g" \
    -e "s|@TLS_NAME@|$tls_name|g" "$template"
