# laserkin: a stateless Deployment. Every replica is interchangeable (no state, no volume), so the
# Service spreads requests over them and the HorizontalPodAutoscaler adds replicas under load.
#
# Resources, sized from the container's measured memory (podman, 2 CPUs, peak RSS; docs/deploy.md):
# - 8.5 MiB idle; 2,000-4,000 distinct default-task POST /solve requests from 16 or 64
#   connections: 22-42 MiB peak (the response cache full of 300 kB bodies included).
# - The worst the default request limits admit: 64 distinct 20,000-point requests at once
#   (20 MB responses each): 617 MiB peak with LASERKIN_CACHE_ENTRIES=16, serving on under a
#   1 GiB limit. (Measured while the response cache was bounded by entries only; it is now
#   also bounded by LASERKIN_CACHE_BYTES, 32 MiB by default, and bodies over a quarter of that
#   are not cached, so 20 MB responses no longer stay in memory after they are sent.)
#   Hence memory request 128Mi (steady load with headroom), limit 1Gi (that worst case + 65%).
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
            # The response cache: 16 recent responses (a default-task one is 300 kB), and at
            # most LASERKIN_CACHE_BYTES (default 32 MiB) in all.
            - name: LASERKIN_CACHE_ENTRIES
              value: "16"
            - name: LASERKIN_SOLVE_TIMEOUT_MS
              value: "10000"
          resources:
            requests:
              cpu: 500m
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 1Gi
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
