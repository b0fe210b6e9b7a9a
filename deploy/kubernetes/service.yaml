apiVersion: v1
kind: Service
metadata:
  name: ipp-server
  labels:
    app.kubernetes.io/name: ipp-server
spec:
  selector:
    app.kubernetes.io/name: ipp-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: kubernetes.io/h2c
