# hairsimd pods. Each pod names its sessions after itself (HAIRSIM_POD), so
# the router can send every call of a session to the pod that holds it.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hairsim
  namespace: hairsim
  labels: {app: hairsim}
spec:
  serviceName: hairsim
  replicas: 3
  podManagementPolicy: Parallel
  selector:
    matchLabels: {app: hairsim}
  template:
    metadata:
      labels: {app: hairsim}
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      # SIGTERM: health goes NOT_SERVING, in-flight calls finish (10 s), exit.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001  # the state volume is writable by hairsimd
        seccompProfile: {type: RuntimeDefault}
      automountServiceAccountToken: false
      containers:
        - name: hairsimd
          image: hairsim/hairsimd:0.1.0
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          # TLS from the hairsim-tls Secret (tls.crt, tls.key for the names
          # hairsim.hairsim.svc.cluster.local and *.hairsim.hairsim.svc.
          # cluster.local; ca.crt, its CA): docs/DEPLOY.md.
          args:
            - --listen=0.0.0.0:50051
            - --tls-cert=/var/run/secrets/hairsim/tls/tls.crt
            - --tls-key=/var/run/secrets/hairsim/tls/tls.key
            - --auth-tokens=/var/run/secrets/hairsim/tokens/tokens
            - --state-dir=/var/lib/hairsim/state
            - --metrics-listen=0.0.0.0:9090
            - --log-format=json
            - --max-sessions=64
            - --threads=2
            - --render-contexts=2
            - --idle-timeout=3600
          env:
            - name: HAIRSIM_POD
              valueFrom:
                fieldRef: {fieldPath: metadata.name}
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9090
          # Health is answered by the server's own threads, but a pod busy
          # stepping and rendering on every core can be slow to schedule
          # them: timeouts of seconds, and liveness only after 30 s of
          # failures.
          # Kubernetes' own gRPC probes speak no TLS: hairctl in the image
          # asks the health service over TLS instead.
          # Started and alive while health answers at all (NOT_SERVING while
          # the pod restores its sessions and jobs); ready once SERVING.
          startupProbe:
            exec: &answering
              command: [/usr/local/bin/hairctl, --server, "127.0.0.1:50051",
                        --tls-ca, /var/run/secrets/hairsim/tls/ca.crt,
                        --tls-server-name, hairsim.hairsim.svc.cluster.local, health, --answering]
            periodSeconds: 2
            timeoutSeconds: 5
            failureThreshold: 30
          readinessProbe:
            exec:
              command: [/usr/local/bin/hairctl, --server, "127.0.0.1:50051",
                        --tls-ca, /var/run/secrets/hairsim/tls/ca.crt,
                        --tls-server-name, hairsim.hairsim.svc.cluster.local, health]
            periodSeconds: 5
            timeoutSeconds: 5
            failureThreshold: 3
          livenessProbe:
            exec: *answering
            periodSeconds: 10
            timeoutSeconds: 10
            failureThreshold: 3
          volumeMounts:
            - {name: tls, mountPath: /var/run/secrets/hairsim/tls, readOnly: true}
            # Tenants (SHA256-OF-TOKEN NAME QUOTA a line) from the
            # hairsim-tokens Secret; after changing it, SIGHUP reloads it.
            - {name: tokens, mountPath: /var/run/secrets/hairsim/tokens, readOnly: true}
            # Every session as a file, so a pod restarted (or rescheduled
            # onto another node with its volume) brings its sessions back.
            - {name: state, mountPath: /var/lib/hairsim}
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "4", memory: 6Gi}
      volumes:
        - name: tls
          secret: {secretName: hairsim-tls, defaultMode: 0440}
        - name: tokens
          secret: {secretName: hairsim-tokens, defaultMode: 0440}
  # One volume a pod, kept across restarts and rescheduling (hairsim-N
  # always gets its own back). A session is its snapshot: ~0.6-1.3 MB for
  # figure 5, up to ~125 MB for the largest a session may be.
  volumeClaimTemplates:
    - metadata:
        name: state
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 10Gi}
