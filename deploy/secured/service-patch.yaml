# This server speaks TLS alone: the base's appProtocol, kubernetes.io/h2c
# (HTTP/2 in the clear), would have gateways and meshes that read it send
# plaintext to a TLS port. Null removes it. (A mesh that goes by port names
# instead, as Istio does without appProtocol, reads `grpc` as gRPC in the
# clear too: rename the port, e.g. to tls-grpc, for one.)
apiVersion: v1
kind: Service
metadata:
  name: ipp-server
spec:
  ports:
    - name: grpc
      port: 50051
      appProtocol: null
