# This server speaks TLS alone: the base's appProtocol, kubernetes.io/h2c
# (HTTP/2 in the clear), would have gateways and meshes that read it send
# plaintext to a TLS port. Null removes it.
apiVersion: v1
kind: Service
metadata:
  name: ipp-server
spec:
  ports:
    - name: grpc
      port: 50051
      appProtocol: null
