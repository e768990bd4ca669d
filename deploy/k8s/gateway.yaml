# The salon's gateway: serves the page and the Connect and gRPC-Web
# protocols to browsers over TLS, and forwards every call to the router
# (which sends a session's calls to its pod), checking the router's
# certificate against the hairsim-router-ca Secret.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hairsim-gateway
  namespace: hairsim
  labels: {app: hairsim-gateway}
spec:
  replicas: 2
  selector:
    matchLabels: {app: hairsim-gateway}
  template:
    metadata:
      labels: {app: hairsim-gateway}
    spec:
      terminationGracePeriodSeconds: 15
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10002
        runAsGroup: 10002
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: gateway
          image: hairsim/hairsim-gateway:0.1.0
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          args:
            - --listen=0.0.0.0:8443
            - --upstream=https://hairsim-router.hairsim.svc.cluster.local:50051
            - --upstream-ca=/var/run/secrets/hairsim/router-ca/ca.crt
            - --tls-cert=/var/run/secrets/hairsim/gateway/tls.crt
            - --tls-key=/var/run/secrets/hairsim/gateway/tls.key
          ports:
            - name: https
              containerPort: 8443
          # Ready while the router answers; alive while the gateway serves.
          readinessProbe:
            httpGet: {path: /readyz, port: https, scheme: HTTPS}
            periodSeconds: 5
            timeoutSeconds: 5
          livenessProbe:
            httpGet: {path: /healthz, port: https, scheme: HTTPS}
            periodSeconds: 10
            timeoutSeconds: 5
          resources:
            requests: {cpu: 250m, memory: 128Mi}
            limits: {cpu: "1", memory: 512Mi}
          volumeMounts:
            - {name: tls, mountPath: /var/run/secrets/hairsim/gateway, readOnly: true}
            - {name: router-ca, mountPath: /var/run/secrets/hairsim/router-ca, readOnly: true}
      volumes:
        # The gateway's certificate, for the name browsers open.
        - name: tls
          secret: {secretName: hairsim-gateway-tls}
        # The CA that signed the router's certificate (which must also carry
        # hairsim-router.hairsim.svc.cluster.local).
        - name: router-ca
          secret: {secretName: hairsim-router-ca}
---
apiVersion: v1
kind: Service
metadata:
  name: hairsim-gateway
  namespace: hairsim
spec:
  type: LoadBalancer
  selector: {app: hairsim-gateway}
  ports:
    - name: https
      port: 443
      targetPort: https
