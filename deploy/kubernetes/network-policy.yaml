# Calls reach the server on its gRPC port alone, and the server reaches
# nothing: it answers calls and makes none (not even DNS lookups). Enforced
# where the cluster's network plugin enforces NetworkPolicy (Calico and
# Cilium do; flannel alone does not). Clients may come from wherever the
# Service is exposed to; where they are known, narrow the rule with `from`
# (their namespaces, or address blocks). The kubelet's probes come from the
# node, which a NetworkPolicy always lets through.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: ipp-server
  labels:
    app.kubernetes.io/name: ipp-server
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: ipp-server
  policyTypes: [Ingress, Egress]
  ingress:
    - ports:
        - port: grpc
          protocol: TCP
  egress: []
