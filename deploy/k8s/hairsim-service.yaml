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
  selector: {app: hairsim}
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
