# One replica with its profiles in SQLite on a PersistentVolumeClaim.
# SQLite allows one writer process, so this overlay never scales: one
# replica, replaced by stopping the old pod before starting the new one.
#   kubectl apply -k deploy/kubernetes/overlays/single
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
  - persistentvolumeclaim.yaml
configMapGenerator:
  - name: stepstare-settings
    behavior: merge
    literals:
      - STEPSTARE_DATABASE=sqlite:///data/stepstare.db
patches:
  - path: deployment.yaml
  # Neither an autoscaler nor a disruption budget fits a single pod.
  # No database to reach: DNS only.
  - target:
      kind: NetworkPolicy
      name: stepstare
    patch: |-
      - op: remove
        path: /spec/egress/1
  - patch: |-
      $patch: delete
      apiVersion: autoscaling/v2
      kind: HorizontalPodAutoscaler
      metadata:
        name: stepstare
  - patch: |-
      $patch: delete
      apiVersion: policy/v1
      kind: PodDisruptionBudget
      metadata:
        name: stepstare
