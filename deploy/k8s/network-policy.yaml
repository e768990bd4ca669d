# Only the router reaches hairsimd's port; the pods make no calls out
# (they need none: no DNS, no other service).
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: hairsim-pods
  namespace: hairsim
spec:
  podSelector:
    matchLabels: {app: hairsim}
  policyTypes: [Ingress, Egress]
  ingress:
    - from:
        - podSelector:
            matchLabels: {app: hairsim-router}
      ports:
        - {protocol: TCP, port: 50051}
    # The metrics (plaintext, with tenants' names and usage) only to
    # Prometheus in the namespace labelled hairsim.io/monitoring=true
    # (label yours: kubectl label namespace monitoring hairsim.io/monitoring=true).
    - from:
        - namespaceSelector:
            matchLabels: {hairsim.io/monitoring: "true"}
          podSelector:
            matchLabels: {app.kubernetes.io/name: prometheus}
      ports:
        - {protocol: TCP, port: 9090}
  egress: []
---
# The router takes client traffic on its port, and reaches the pods and the
# cluster's DNS (it resolves each pod's name per request).
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: hairsim-router
  namespace: hairsim
spec:
  podSelector:
    matchLabels: {app: hairsim-router}
  policyTypes: [Ingress, Egress]
  ingress:
    - ports:
        - {protocol: TCP, port: 8080}
  egress:
    - to:
        - podSelector:
            matchLabels: {app: hairsim}
      ports:
        - {protocol: TCP, port: 50051}
    - to:
        - namespaceSelector: {}
          podSelector:
            matchLabels: {k8s-app: kube-dns}
      ports:
        - {protocol: UDP, port: 53}
        - {protocol: TCP, port: 53}
---
# The gateway takes browsers' traffic on its port, and reaches only the
# router and the cluster's DNS.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: hairsim-gateway
  namespace: hairsim
spec:
  podSelector:
    matchLabels: {app: hairsim-gateway}
  policyTypes: [Ingress, Egress]
  ingress:
    - ports:
        - {protocol: TCP, port: 8443}
  egress:
    - to:
        - podSelector:
            matchLabels: {app: hairsim-router}
      ports:
        - {protocol: TCP, port: 8080}
    - to:
        - namespaceSelector: {}
          podSelector:
            matchLabels: {k8s-app: kube-dns}
      ports:
        - {protocol: UDP, port: 53}
        - {protocol: TCP, port: 53}
