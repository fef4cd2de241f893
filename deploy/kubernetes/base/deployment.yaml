apiVersion: apps/v1
kind: Deployment
metadata:
  name: stepstare
spec:
  replicas: 2
  revisionHistoryLimit: 5
  strategy:
    type: RollingUpdate
    rollingUpdate:
      # A new pod must be ready before an old one stops taking requests.
      maxSurge: 1
      maxUnavailable: 0
  selector:
    matchLabels:
      app.kubernetes.io/component: api
  template:
    metadata:
      labels:
        app.kubernetes.io/component: api
    spec:
      # Above the shutdown delay plus the drain deadline (5 s + 10 s in the
      # settings), so that the kubelet's SIGKILL never cuts a drain short.
      terminationGracePeriodSeconds: 30
      # Service links would put STEPSTARE_PORT=tcp://… and the like into the
      # environment, beside the service's own STEPSTARE_* settings.
      enableServiceLinks: false
      automountServiceAccountToken: false
      securityContext:
        # The image's user (docker/Dockerfile).
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: stepstare
          image: stepstare
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          envFrom:
            - configMapRef:
                name: stepstare-settings
          env:
            # Profile writes need `Authorization: Bearer <token>` when set.
            - name: STEPSTARE_API_TOKEN
              valueFrom:
                secretKeyRef:
                  name: stepstare-secrets
                  key: api-token
                  optional: true
          # From the load test: 2 652 plans per server CPU-second, and at
          # most 41.4 MB resident during its 100 000-line streamed batches;
          # the memory limit leaves room for the largest plans
          # (STEPSTARE_MAX_CELLS).
          resources:
            requests:
              cpu: "1"
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 512Mi
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          # /readyz also reaches the profile store, and answers 503 from
          # SIGTERM on.
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 2
            timeoutSeconds: 3
            failureThreshold: 1
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 16Mi
