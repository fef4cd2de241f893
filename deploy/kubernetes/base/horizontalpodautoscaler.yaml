# Planning is CPU-bound, so CPU is the signal. Capacity measured by the
# load test (`cargo run --release -p stepstare-load`, its `capacity:`
# line; docs/deployment.md, "Sizing replicas"): 2 652 plans per server
# CPU-second on 2026-12-22, paper-sized ROIs with the tour. A replica at
# its request of one core so serves about 2 500 plans a second, and the
# 70 % target adds one when the replicas average about 1 800 a second.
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
