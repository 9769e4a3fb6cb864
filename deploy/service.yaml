# laserkin: a ClusterIP Service, port 80 to the pods' 8080. Put an Ingress or a LoadBalancer in
# front of it to reach it from outside the cluster; WebSocket (/ws/solve) passes through as is.
apiVersion: v1
kind: Service
metadata:
  name: laserkin
  labels:
    app.kubernetes.io/name: laserkin
    app.kubernetes.io/component: api
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: laserkin
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
