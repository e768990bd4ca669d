# nginx router: one address for all clients; routes each session's calls to
# its pod by the x-session-id header (see deploy/nginx/hairsim.conf.template).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hairsim-router
  namespace: hairsim
  labels: {app: hairsim-router}
spec:
  replicas: 2
  selector:
    matchLabels: {app: hairsim-router}
  template:
    metadata:
      labels: {app: hairsim-router}
    spec:
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 101  # the image's nginx user
        runAsGroup: 101
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: nginx
          image: nginx:1.22
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          command: ["nginx", "-c", "/etc/hairsim/nginx.conf", "-g", "daemon off;"]
          ports:
            - name: grpc
              containerPort: 8080
          volumeMounts:
            - {name: config, mountPath: /etc/hairsim}
            - {name: run, mountPath: /var/run/hairsim}
            - {name: tls, mountPath: /var/run/secrets/hairsim/router, readOnly: true}
            - {name: pods-ca, mountPath: /var/run/secrets/hairsim/pods-ca, readOnly: true}
          readinessProbe:
            tcpSocket: {port: 8080}
            periodSeconds: 5
            timeoutSeconds: 3
          livenessProbe:
            tcpSocket: {port: 8080}
            periodSeconds: 10
            timeoutSeconds: 5
          resources:
            requests: {cpu: 250m, memory: 128Mi}
            limits: {cpu: "1", memory: 512Mi}
      volumes:
        - name: config
          configMap: {name: hairsim-router}
        # Pid, logs and nginx's temporary files (request bodies over its
        # buffers: snapshots); the root filesystem is read-only.
        - name: run
          emptyDir: {sizeLimit: 512Mi}
        # The router's own certificate, for the name clients use, and the
        # pods' CA, to check the pods it re-encrypts to.
        - name: tls
          secret: {secretName: hairsim-router-tls}
        - name: pods-ca
          secret:
            secretName: hairsim-tls
            items: [{key: ca.crt, path: ca.crt}]
---
apiVersion: v1
kind: Service
metadata:
  name: hairsim-router
  namespace: hairsim
spec:
  type: LoadBalancer
  selector: {app: hairsim-router}
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
