#!/usr/bin/env bash
# Makes a test CA and, signed by it, a server certificate for the names
# given and a client certificate, with Debian's openssl.
# Usage: make_certs.sh DIR NAME... (DNS names; IP addresses as IP:1.2.3.4)
# Writes DIR/ca.crt, DIR/server.{crt,key}, DIR/client.{crt,key}; a second
# CA, DIR/other-ca.crt, that signed none of them.
set -euo pipefail
dir=$1
shift
san=""
for n in "$@"; do
  case $n in IP:*) san="$san,$n" ;; *) san="$san,DNS:$n" ;; esac
done
san=${san#,}
cd "$dir"
ossl() { openssl "$@" 2>/dev/null; }
ossl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=hairsim-test-ca -keyout ca.key -out ca.crt
ossl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=other-ca -keyout other-ca.key -out other-ca.crt
ossl req -newkey rsa:2048 -nodes -subj /CN=hairsimd -keyout server.key -out server.csr
printf 'subjectAltName=%s\nextendedKeyUsage=serverAuth\n' "$san" >server.ext
ossl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 -extfile server.ext -out server.crt
ossl req -newkey rsa:2048 -nodes -subj /CN=salon-client -keyout client.key -out client.csr
printf 'extendedKeyUsage=clientAuth\n' >client.ext
ossl x509 -req -in client.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 -extfile client.ext -out client.crt
chmod 644 ./*.key
