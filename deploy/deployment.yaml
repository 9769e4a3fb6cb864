# laserkin: a stateless Deployment. Every replica is interchangeable (no state, no volume), so the
# Service spreads requests over them and the HorizontalPodAutoscaler adds replicas under load.
#
# Resources, sized from the container's measured memory (podman, 2 CPUs; docs/deploy.md):
# - RSS 8.5 MiB idle; POST /solve {} from 16 connections: 17-22 MiB peak; from 64: 18 MiB.
# - The worst the default limits admit: 64 requests of 20,000 points each (20 MB responses)
#   at once peaked at 429 MiB (VmHWM), and the container kept serving under a 768 MiB limit.
#   Hence memory request 128Mi (steady load with headroom), limit 768Mi (the worst case + 75%).
# - CPU: a default solve (all four methods) takes about 1 ms of one core. Request 500m (the
#   HPA's 100%), limit 2 cores, and LASERKIN_SOLVE_THREADS=2 to match (solves computing at
#   once: one per core).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: laserkin
  labels:
    app.kubernetes.io/name: laserkin
    app.kubernetes.io/component: api
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: laserkin
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: laserkin
        app.kubernetes.io/component: api
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      # preStop (3 s) + graceful shutdown (in-flight solves finish, at most the 10 s solve
      # budget; WebSockets closed with 1001) fit in the default 30 s.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: laserkin
      containers:
        - name: laserkin
          # kustomization.yaml sets the registry and tag (images:); push the image built from
          # the repository's Dockerfile there.
          image: laserkin:latest
          imagePullPolicy: IfNotPresent
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: LASERKIN_ADDR
              value: "0.0.0.0:8080"
            - name: LASERKIN_LOG_FORMAT
              value: "json"
            - name: RUST_LOG
              value: "info"
            # One solve computing per core of the CPU limit; further admitted solves wait
            # their turn (up to LASERKIN_MAX_CONCURRENT_SOLVES, default 64, then 503 with
            # Retry-After). Keep it equal to limits.cpu.
            - name: LASERKIN_SOLVE_THREADS
              value: "2"
            - name: LASERKIN_SOLVE_TIMEOUT_MS
              value: "10000"
          resources:
            requests:
              cpu: 500m
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 768Mi
          # Give the endpoints controller a moment to take the pod out of the Service before
          # SIGTERM stops the listener, so that no new connection meets a closed port during a
          # rolling update. The server itself then stops within milliseconds.
          lifecycle:
            preStop:
              exec:
                command: ["/bin/sleep", "3"]
          readinessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 1
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
            successThreshold: 1
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            runAsGroup: 10001
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            privileged: false
            capabilities:
              drop: ["ALL"]
            seccompProfile:
              type: RuntimeDefault
