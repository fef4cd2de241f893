# The stepstare service without its store: a Deployment of stateless
# planning replicas behind a Service. Deploy an overlay, not this:
#   kubectl apply -k deploy/kubernetes/overlays/single     (SQLite, 1 pod)
#   kubectl apply -k deploy/kubernetes/overlays/replicas   (PostgreSQL, 2+)
# The Deployment's image is named `stepstare`, which no registry serves:
# point it at yours in your own overlay (an `images:` entry), or with
#   kustomize edit set image stepstare=registry.example/stepstare:1.0
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/name: stepstare
      app.kubernetes.io/part-of: stepstare
    includeSelectors: true
resources:
  - deployment.yaml
  - service.yaml
  - poddisruptionbudget.yaml
  - horizontalpodautoscaler.yaml
  - networkpolicy.yaml
# The settings every replica reads as STEPSTARE_* variables (the names
# and meanings of `stepstare serve --help`). A change gives the ConfigMap a
# new name (kustomize's hash suffix), so the Deployment rolls.
configMapGenerator:
  - name: stepstare-settings
    literals:
      - STEPSTARE_LISTEN=0.0.0.0:8080
      - STEPSTARE_LOG_FORMAT=json
      # After SIGTERM: /readyz answers 503 for 5 s while every other
      # request is still served (endpoints and load balancers take that
      # long to stop sending), then open requests get 10 s to finish.
      # terminationGracePeriodSeconds (30) covers both.
      - STEPSTARE_SHUTDOWN_DELAY_MS=5000
      - STEPSTARE_DRAIN_TIMEOUT_MS=10000
      # STEPSTARE_PLANNER_THREADS is left to its default, the cores Rust's
      # available_parallelism reports, which follows the container's CPU
      # limit (the cgroup quota, rounded down).
