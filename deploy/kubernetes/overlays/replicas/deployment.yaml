apiVersion: apps/v1
kind: Deployment
metadata:
  name: stepstare
spec:
  template:
    spec:
      containers:
        - name: stepstare
          env:
            - name: STEPSTARE_DATABASE
              valueFrom:
                secretKeyRef:
                  name: stepstare-secrets
                  key: database-url
