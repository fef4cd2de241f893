# The SQLite database: the profiles are the only state.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: stepstare-data
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 1Gi
