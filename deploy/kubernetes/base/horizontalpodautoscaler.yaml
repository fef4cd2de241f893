# Planning is CPU-bound, so CPU is the signal. Capacity measured by the
# load test (stepstare-load, docs/performance.md): about 2 500 small plans
# a second per core, so a replica at its request of one core serves about
# 2 500 a second, and the target of 70 % adds a replica from about 1 750 a
# second each (docs/deployment.md, "Sizing").
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: stepstare
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: stepstare
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
