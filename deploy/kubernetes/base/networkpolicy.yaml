# In: the service port only. Out: DNS and PostgreSQL (port 5432) only.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: stepstare
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/component: api
  policyTypes: ["Ingress", "Egress"]
  ingress:
    - ports:
        - port: http
          protocol: TCP
  egress:
    - ports:
        - port: 53
          protocol: UDP
        - port: 53
          protocol: TCP
    - ports:
        - port: 5432
          protocol: TCP
