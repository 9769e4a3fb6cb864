# laserkin: keep at least one replica serving through voluntary disruptions (node drains).
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: laserkin
  labels:
    app.kubernetes.io/name: laserkin
    app.kubernetes.io/component: api
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: laserkin
