# Headless service: gives each pod a stable DNS name
# (hairsim-N.hairsim.hairsim.svc.cluster.local) that the router resolves.
apiVersion: v1
kind: Service
metadata:
  name: hairsim
  namespace: hairsim
  labels: {app: hairsim}
spec:
  clusterIP: None
  # A pod's DNS name stays while a readiness blip marks it not ready, so
  # the router keeps reaching the sessions it holds.
  publishNotReadyAddresses: true
  selector: {app: hairsim}
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
