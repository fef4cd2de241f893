# Two or more replicas (the base's autoscaler: 2 to 10) sharing one
# PostgreSQL database, and a PostgreSQL of their own to try it out:
#   kubectl apply -k deploy/kubernetes/overlays/replicas
# With a database of your own, drop `postgresql.yaml` from the resources
# and put its URL in secrets.env as `database-url`.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
  - postgresql.yaml
labels:
  - pairs:
      app.kubernetes.io/part-of: stepstare
# The example values in secrets.env are for trying this out only: write
# your own before the first start (the database keeps the password it was
# created with), or create the Secret `stepstare-secrets` by other means
# and delete this generator.
secretGenerator:
  - name: stepstare-secrets
    envs:
      - secrets.env
patches:
  - path: deployment.yaml
